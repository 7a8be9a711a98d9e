"""Names of the graph (psp_ros.ros.topics): namespaces, and names relative to them."""

from __future__ import annotations

import pytest

from psp_ros.ros import topics
from psp_ros.ros.topics import check_namespace, clock_topic, diagnostic_name, qualified


@pytest.mark.parametrize(("given", "namespace"), [
    ("/psp", "/psp"), ("m2", "/m2"), ("/m2/", "/m2"), ("/lab/m_3", "/lab/m_3"), ("/", "/"),
    (" /m2 ", "/m2")])
def test_a_namespace_is_written_as_ros_writes_it(given: str, namespace: str) -> None:
    assert check_namespace(given) == namespace


@pytest.mark.parametrize("bad", ["/2m", "/m-2", "/m 2", "/a//b", "", "/ä", "~/x"])
def test_a_namespace_ros_would_refuse_is_refused_with_what_one_is(bad: str) -> None:
    with pytest.raises(ValueError, match=r"is not a ROS namespace: use /NAME.*e\.g\. /m2"):
        check_namespace(bad)


def test_every_match_topic_is_relative_but_those_ros_tools_listen_on() -> None:
    relative = [topics.WORLD_STATE, topics.RIGHT_COMMAND, topics.MARKERS, topics.SWAP_REQUEST,
                topics.SWAP_RESULT, topics.HISTORY_SERVICE, topics.OPPONENT_EXPECTED,
                topics.RECORDER_STARTUP, topics.player_command(3), topics.player_status(3)]
    assert not [t for t in relative if t.startswith("/")]
    assert topics.CLOCK == "/clock" and topics.DIAGNOSTICS == "/diagnostics"


def test_names_in_a_namespace() -> None:
    assert qualified(topics.WORLD_STATE) == "/psp/world_state"
    assert qualified(topics.player_command(7), "/m2") == "/m2/left/player_7/command"
    assert qualified(topics.WORLD_STATE, "/") == "/world_state"
    assert qualified(topics.DIAGNOSTICS, "/m2") == "/diagnostics"  # absolute: as it is


def test_each_match_has_a_clock_of_its_own_but_the_default_keeps_slash_clock() -> None:
    assert clock_topic() == clock_topic("/psp") == "/clock"
    assert clock_topic("/m2") == "/m2/clock"
    assert clock_topic("/lab/m2") == "/lab/m2/clock"


def test_each_referee_reports_under_its_own_name() -> None:
    assert diagnostic_name("/psp/referee") != diagnostic_name("/m2/referee")
    assert diagnostic_name("/m2/referee") == "psp_ros: /m2/referee"
