"""StateFanOut: 11 player nodes fed by one subscription act as 11 that subscribe alone.

In process, no referee: the world states of a headless match are serialized as the
referee sends them and handed to (a) 11 nodes behind one ``StateFanOut`` and (b) 11
nodes each decoding on its own, as separate processes do. Every node must publish
the same commands in both, and every node keeps its own brain (for psp: its own
learner object, nothing that learns is shared).
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import rclpy
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

from psp_ros.experiments.match import Match
from psp_ros.ros.codec import player_command_from_serialized, world_state_to_msg
from psp_ros.ros.player_node import PlayerNode
from psp_ros.ros.runtime import StateFanOut
from psp_ros.sim.config import load_sim_config

CYCLES = 300
SEED = 2


class Recorder:
    """Stands in for a node's command publisher: keeps what would have been sent."""

    def __init__(self) -> None:
        self.sent: list[tuple[int, int, int, float, float]] = []

    def publish(self, data: bytes) -> None:  # a serialized PlayerCommand
        cycle, _, unum, kind, power, direction = player_command_from_serialized(data)
        self.sent.append((cycle, unum, kind, power, direction))


@pytest.fixture
def context(ros_env: dict[str, str]) -> Iterator[rclpy.Context]:
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def world_states(cycles: int) -> list[bytes]:
    """The serialized world states of the first ``cycles`` cycles of a headless match."""
    match = Match("non-planning", "opp_a", load_sim_config(), SEED)
    data = [serialize_message(world_state_to_msg(match.state))]
    for _ in range(cycles):
        match.step()
        data.append(serialize_message(world_state_to_msg(match.state)))
    return data


def players(ctx: rclpy.Context, team: str) -> list[PlayerNode]:
    nodes = [PlayerNode(unum=u, subscribe=False, context=ctx,
                        parameter_overrides=[Parameter("team", value=team),
                                             Parameter("seed", value=SEED)])
             for u in range(1, 12)]
    for node in nodes:
        node._answer_pub = Recorder()
    return nodes


@pytest.mark.ros
@pytest.mark.parametrize("team", ["non-planning", "psp"])
def test_fan_out_gives_every_node_its_own_commands(context: rclpy.Context, team: str) -> None:
    data = world_states(CYCLES)
    fanned = players(context, team)
    fan = StateFanOut(fanned[0], fanned)
    for d in data:
        fan._on_state(d)
    fanned_sent = [n._answer_pub.sent for n in fanned]
    fanned_teams = [n.brain.team for n in fanned]
    for n in fanned:
        n.destroy_node()

    alone = players(context, team)
    own = [StateFanOut(n, [n]) for n in alone]  # as a node that subscribes itself
    for d in data:
        for f in own:
            f._on_state(d)
    alone_sent = [n._answer_pub.sent for n in alone]

    assert all(len(s) == len(data) for s in fanned_sent)
    assert [s[-1][:2] for s in fanned_sent] == [(CYCLES, u) for u in range(1, 12)]
    assert fanned_sent == alone_sent  # bit for bit: floats compared exactly
    assert len({id(t) for t in fanned_teams}) == 11
    if team == "psp":  # each node learns on its own: no learner is shared
        assert len({id(t.chooser) for t in fanned_teams}) == 11
    for n in alone:
        n.destroy_node()


@pytest.mark.ros
def test_fan_out_subscribes_once_and_counts_bad_states(context: rclpy.Context) -> None:
    nodes = players(context, "idle")
    fan = StateFanOut(nodes[0], nodes)
    assert [len(list(n.subscriptions)) for n in nodes] == [1] + [0] * 10
    fan._on_state(b"\x00\x01\x00\x00" + bytes(20))  # too short for its layout
    assert [n.bad_states for n in nodes] == [1] * 11
    assert all(n._answer_pub.sent == [] for n in nodes)
    for n in nodes:
        n.destroy_node()
