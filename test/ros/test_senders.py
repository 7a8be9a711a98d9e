"""Binding a topic to the publisher of the node the match expects (psp_ros/ros/senders.py),
without a ROS graph: GIDs are bytes, the graph a fake look-up, the clock a number."""

from __future__ import annotations

import inspect

from psp_ros.ros.runtime import _WithSender
from psp_ros.ros.senders import GidNames, Sender, SenderBinding, gid_key, node_fqn

TOPIC = "/psp/left/player_3/command"
REAL, RESPAWNED, COPY, STRAY = (bytes([n]) * 16 for n in (1, 2, 3, 4))


def binding() -> SenderBinding:
    return SenderBinding(TOPIC, "/psp/player_3")


def test_the_expected_nodes_first_publisher_is_bound_and_others_are_foreign():
    b = binding()
    assert b.judge(STRAY, "/psp/stray") is Sender.FOREIGN
    assert b.judge(REAL, "/psp/player_3") is Sender.BOUND
    assert b.judge(REAL, None) is Sender.BOUND  # bound: no name needed any more
    assert b.judge(STRAY, "/psp/stray", stalled=True) is Sender.FOREIGN  # never its turn
    assert (b.bound, b.bound_name, b.binds) == (REAL, "/psp/player_3", 1)
    assert b.foreign == {"/psp/stray": 2} and b.foreign_samples == 2
    assert b.new_foreign() == ["/psp/stray"] and b.new_foreign() == []  # named once


def test_a_publisher_the_graph_does_not_name_yet_is_neither():
    b = binding()
    assert b.judge(REAL, None) is Sender.UNKNOWN
    assert b.bound is None and b.unknown == 1 and not b.foreign


def test_a_respawned_node_takes_over_only_once_the_bound_one_has_stalled():
    b = binding()
    b.judge(REAL, "/psp/player_3")
    # Not stalled, and the bound one has not answered yet: maybe its successor, maybe
    # a copy; ignored, uncounted.
    assert b.judge(RESPAWNED, "/psp/player_3") is Sender.UNKNOWN
    assert b.bound == REAL and not b.foreign
    assert b.judge(RESPAWNED, "/psp/player_3", stalled=True) is Sender.BOUND
    assert (b.bound, b.binds) == (RESPAWNED, 2)
    assert b.judge(REAL, "/psp/player_3") is Sender.UNKNOWN  # the old one, if it comes back


def test_a_second_live_copy_of_the_node_is_foreign():
    b = binding()
    b.judge(REAL, "/psp/player_3")
    assert b.judge(COPY, "/psp/player_3", answered=True) is Sender.FOREIGN
    assert b.bound == REAL and b.foreign == {"/psp/player_3": 1}


def test_with_no_expected_name_the_first_publisher_of_any_name_is_bound():
    b = SenderBinding("/psp/right/command", None)  # an external opponent
    assert b.judge(STRAY, "/lab/their_team") is Sender.BOUND
    assert b.judge(COPY, "/lab/second_team", answered=True) is Sender.FOREIGN
    assert b.judge(REAL, "/lab/other", stalled=True) is Sender.BOUND  # a swap


def test_names_are_looked_up_once_per_new_gid_and_not_in_a_flood():
    now = [0.0]
    graph: list[tuple[list[int], str]] = []
    asked: list[str] = []

    def lookup(topic: str):
        asked.append(topic)
        return [(bytes(g), name) for g, name in graph]

    names = GidNames(lookup, lambda: now[0], min_interval=0.1)
    assert names.name(TOPIC, REAL) is None  # not on the graph yet
    assert names.name(TOPIC, REAL) is None and len(asked) == 1  # not asked again at once
    graph.append((list(REAL) + [0] * 8, "/psp/player_3"))  # the graph's 24-byte form
    now[0] = 0.1
    assert names.name(TOPIC, REAL) == "/psp/player_3" and len(asked) == 2
    for _ in range(100):
        assert names.name(TOPIC, REAL) == "/psp/player_3"
    assert len(asked) == 2 and names.lookups == 2  # cached: no query per message


def test_gids_and_node_names_take_the_forms_both_ends_give():
    assert gid_key([1] * 16 + [0] * 8) == bytes([1]) * 16
    assert gid_key(bytes(range(16))) == bytes(range(16))
    assert node_fqn("/psp", "player_3") == "/psp/player_3"
    assert node_fqn("/", "stray") == "/stray"


def test_the_sender_callback_takes_both_executors_calling_forms():
    got = []
    cb = _WithSender(lambda data, gid: got.append((data, gid)))
    params = inspect.signature(cb).parameters
    assert len(params) == 2  # so rclpy hands it the message info
    info = {"publisher_gid": {"implementation_identifier": "rmw_fastrtps_cpp",
                              "data": bytes(range(16))}}
    cb(b"abc", info)  # SingleThreadedExecutor: (message, info)
    cb((b"def", info))  # rclpy 9.1's EventsExecutor: one (message, info) tuple
    assert got == [(b"abc", bytes(range(16))), (b"def", bytes(range(16)))]


def test_expect_moves_the_topic_to_another_node_and_lets_the_old_one_go():
    b = SenderBinding("/psp/right/command", None)  # away: external
    assert b.judge(b"ext", "/psp/my_opponent") is Sender.BOUND
    b.expect("/psp/opponent")  # swapped to a registered brain
    assert b.judge(b"ext", "/psp/my_opponent") is Sender.FOREIGN  # let go, counted
    assert b.judge(b"opp", "/psp/opponent") is Sender.BOUND
    assert b.foreign == {"/psp/my_opponent": 1}
    b.expect(None)  # back to external: the brain is stopped, and stalls
    assert b.judge(b"opp", "/psp/opponent") is Sender.BOUND  # still bound until it does
    assert b.judge(b"ext2", "/psp/theirs", stalled=True) is Sender.BOUND
