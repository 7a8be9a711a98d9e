"""The rules of bag play without a graph: the bag's match namespace, where each topic
goes, the QoS it is played with, the topics chosen, when each message is due."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

from psp_ros.ros import qos, topics
from psp_ros.ros.playback import (
    WORLD_STATE_TYPE,
    Pace,
    match_namespace,
    playback_qos,
    renamed,
    select_topics,
)
from psp_ros.ros.recorder import match_topics, offered_qos


def conns(*pairs: tuple[str, str]) -> list[SimpleNamespace]:
    return [SimpleNamespace(topic=t, msgtype=k) for t, k in pairs]


def test_the_match_namespace_is_the_prefix_of_the_world_state_topic() -> None:
    assert match_namespace(conns(("/psp/world_state", WORLD_STATE_TYPE),
                                 ("/clock", "rosgraph_msgs/msg/Clock"))) == "/psp"
    assert match_namespace(conns(("/a/b/world_state", WORLD_STATE_TYPE))) == "/a/b"
    assert match_namespace(conns(("/world_state", WORLD_STATE_TYPE))) == "/"
    # No world state, one of another type, or two matches: no namespace of the bag.
    assert match_namespace(conns(("/clock", "rosgraph_msgs/msg/Clock"))) is None
    assert match_namespace(conns(("/psp/world_state", "std_msgs/msg/String"))) is None
    assert match_namespace(conns(("/psp/world_state", WORLD_STATE_TYPE),
                                 ("/m2/world_state", WORLD_STATE_TYPE))) is None


def test_a_match_moves_to_another_namespace_with_its_clock() -> None:
    for name, _, _ in match_topics("/psp"):
        moved = renamed(name, "/psp", "/replay")
        if name == topics.DIAGNOSTICS:  # shared by every match: where it was
            assert moved == name
        elif name == topics.CLOCK:
            assert moved == "/replay/clock"
        else:
            assert moved == "/replay" + name.removeprefix("/psp")
    assert renamed("/m2/clock", "/m2", "/psp") == "/clock"  # the default match's clock
    assert renamed("/m2/world_state", "/m2", "/a/b") == "/a/b/world_state"
    assert renamed("/pspx/world_state", "/psp", "/replay") == "/pspx/world_state"
    assert renamed("/rosout", "/psp", "/replay") == "/rosout"
    assert renamed("/psp/world_state", "/psp", None) == "/psp/world_state"
    assert renamed("/psp/world_state", None, "/replay") == "/psp/world_state"


@pytest.mark.parametrize("profile", [qos.WORLD_STATE_PUB_QOS, qos.CLOCK_QOS, qos.STATUS_QOS,
                                     qos.DIAGNOSTICS_QOS, qos.MARKERS_QOS])
def test_a_topic_is_played_with_its_recorded_writers_qos(profile) -> None:
    played = playback_qos([offered_qos(profile)])
    assert (played.history, played.depth, played.reliability, played.durability) == (
        profile.history, profile.depth, profile.reliability, profile.durability)


def test_several_writers_give_a_qos_that_every_reader_of_theirs_matches() -> None:
    played = playback_qos([offered_qos(qos.STATUS_QOS), offered_qos(qos.CLOCK_QOS)])
    assert played.reliability == ReliabilityPolicy.BEST_EFFORT
    assert played.durability == DurabilityPolicy.VOLATILE
    assert played.depth == 1
    none = playback_qos([])
    assert (none.history, none.depth, none.reliability) == (
        HistoryPolicy.KEEP_LAST, 10, ReliabilityPolicy.RELIABLE)


def test_topics_are_named_as_recorded_or_relative_to_the_match() -> None:
    bag = ["/clock", "/psp/world_state", "/psp/left/player_3/command"]
    assert select_topics(bag, ["world_state", "/clock", "left/player_3/command"], "/psp") \
        == (["/psp/world_state", "/clock", "/psp/left/player_3/command"], [])
    assert select_topics(bag, ["world_state", "/psp/world_state"], "/psp") == (
        ["/psp/world_state"], [])
    assert select_topics(bag, ["nope", "/psp/nope"], "/psp") == ([], ["nope", "/psp/nope"])
    assert select_topics(bag, ["world_state"], None) == ([], ["world_state"])
    assert select_topics(bag, ["clock"], "/psp") == (["/clock"], [])
    assert select_topics(["/m2/clock"], ["clock"], "/m2") == (["/m2/clock"], [])


def test_each_message_is_due_at_its_recorded_offset_over_the_rate() -> None:
    pace = Pace(first=5_000_000_000, start=100.0, rate=2.0)
    assert pace.due(5_000_000_000) == 100.0
    assert pace.due(7_000_000_000) == pytest.approx(101.0)
    assert pace.bag_time(101.0) == 7_000_000_000
    assert pace.bag_time(99.0) == 5_000_000_000  # before the start: the first time
    with pytest.raises(ValueError, match="rate is > 0"):
        Pace(0, 0.0, 0.0)
