"""The referee counts the answers to a cycle it republished as repeats, not as drops.

In process, no spinning: the referee's handlers are called as the executor would call
them. Two controlled players, no opponent. Before the kick-off cycle 0 is republished;
player 1's second answer to it, and one arriving after the kick-off, are repeats. A
second answer to a cycle that was not republished, or an answer to an older cycle that
was not, are still dropped and counted as duplicate and stale_cycle.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from rclpy.parameter import Parameter

from psp_ros.ros.codec import player_command_to_serialized
from psp_ros.ros.referee_node import RefereeNode
from psp_ros.sim.state import CommandKind, Side


@pytest.fixture
def referee(context: rclpy.Context) -> Iterator[RefereeNode]:
    node = RefereeNode(context=context, parameter_overrides=[
        Parameter("left_unums", value=[1, 2]), Parameter("expect_opponent", value=False)])
    try:
        yield node
    finally:
        node.destroy_node()


def answer(referee: RefereeNode, unum: int, cycle: int) -> None:
    gid = bytes([unum]) * 16  # as if player_N's publisher had been bound (no graph here)
    referee._bindings[unum].bound = gid
    referee._on_player_command(unum, player_command_to_serialized(
        cycle, Side.LEFT, unum, CommandKind.NONE), gid)


@pytest.mark.ros
def test_repeats_of_a_republished_cycle_are_not_drops(referee: RefereeNode) -> None:
    answer(referee, 1, 0)
    referee._on_tick()  # start-up: player 2 has not answered, cycle 0 goes out again
    answer(referee, 1, 0)  # player 1 answers the republished cycle again
    answer(referee, 2, 0)  # everyone has answered: kick-off, cycle 1 is open
    assert referee._state.cycle == 1
    answer(referee, 1, 0)  # a late repeat of the republished cycle 0
    answer(referee, 1, 1)
    answer(referee, 1, 1)  # cycle 1 was never republished: a real duplicate
    answer(referee, 2, 1)  # cycle 2 is open
    answer(referee, 2, 1)  # late, and cycle 1 was never republished: stale
    counters = referee.counters()
    assert counters["repeats"] == 2
    assert {k: v for k, v in counters["dropped"].items() if v} == {"duplicate": 1,
                                                                   "stale_cycle": 1}
