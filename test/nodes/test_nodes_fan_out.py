"""StateFanOut: 11 player nodes fed by one subscription act as 11 that subscribe alone.

In process, no referee: the world states of a headless match are serialized as the
referee sends them and handed to (a) 11 nodes behind one ``StateFanOut`` and (b) 11
nodes each decoding on its own, as separate processes do. Every node must publish
the same commands in both, and every node keeps its own brain (for psp: its own
learner object, nothing that learns is shared). The commands leave once every node
has answered the cycle (``send_together``), or each as soon as computed.
"""

from __future__ import annotations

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

REFEREE_GID = bytes(range(16))  # the match's referee, as if bound from the graph


def feed(fan: StateFanOut, data: bytes) -> None:
    """Hand ``data`` to ``fan`` as a world state from the match's referee."""
    fan.referee.bound = REFEREE_GID
    fan._on_state(data, REFEREE_GID)


class Recorder:
    """Stands in for a node's command publisher: keeps what would have been sent (and,
    given a shared ``events`` list, when: ``("send", unum)``)."""

    def __init__(self, events: list[tuple[str, int]] | None = None) -> None:
        self.sent: list[tuple[int, int, int, float, float]] = []
        self.events = events

    def publish(self, data: bytes) -> None:  # a serialized PlayerCommand
        cycle, _, unum, kind, power, direction = player_command_from_serialized(data)
        self.sent.append((cycle, unum, kind, power, direction))
        if self.events is not None:
            self.events.append(("send", unum))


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
        feed(fan, d)
    fanned_sent = [n._answer_pub.sent for n in fanned]
    fanned_teams = [n.brain.team for n in fanned]
    for n in fanned:
        n.destroy_node()

    alone = players(context, team)
    own = [StateFanOut(n, [n]) for n in alone]  # as a node that subscribes itself
    for d in data:
        for f in own:
            feed(f, d)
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
    feed(fan, b"\x00\x01\x00\x00" + bytes(20))  # too short for its layout
    assert [n.bad_states for n in nodes] == [1] * 11
    assert all(n._answer_pub.sent == [] for n in nodes)
    for n in nodes:
        n.destroy_node()


def logged_players(ctx: rclpy.Context, events: list[tuple[str, int]],
                   fail_unum: int | None = None) -> list[PlayerNode]:
    """Idle players whose answers and sends are logged in ``events``, in order; the
    brain of ``fail_unum`` raises."""
    nodes = players(ctx, "idle")
    for node in nodes:
        node._answer_pub = Recorder(events)
        answer = node.answer

        def logged(state, unum=node.unum, answer=answer):
            events.append(("answer", unum))
            if unum == fail_unum:
                raise RuntimeError("a brain failed")
            return answer(state)
        node.answer = logged
    return nodes


@pytest.mark.ros
def test_fan_out_sends_the_commands_once_every_node_has_answered(
        context: rclpy.Context) -> None:
    data = world_states(2)
    events: list[tuple[str, int]] = []
    nodes = logged_players(context, events)
    fan = StateFanOut(nodes[0], nodes)
    feed(fan, data[1])
    unums = range(1, 12)
    assert events == [("answer", u) for u in unums] + [("send", u) for u in unums]

    events.clear()  # the referee republishes a cycle: the same answers, no brain asked
    feed(fan, data[1])
    assert events == [("send", u) for u in unums]
    assert all(n._answer_pub.sent[0] == n._answer_pub.sent[1] for n in nodes)
    for n in nodes:
        n.destroy_node()

    events.clear()  # apart: each node sends as soon as it has answered
    nodes = logged_players(context, events)
    feed(StateFanOut(nodes[0], nodes, send_together=False), data[1])
    assert events == [e for u in unums for e in (("answer", u), ("send", u))]
    for n in nodes:
        n.destroy_node()


@pytest.mark.ros
def test_a_failing_node_does_not_hold_back_the_answers_before_it(
        context: rclpy.Context) -> None:
    data = world_states(1)
    events: list[tuple[str, int]] = []
    nodes = logged_players(context, events, fail_unum=5)
    fan = StateFanOut(nodes[0], nodes)
    with pytest.raises(RuntimeError, match="a brain failed"):
        feed(fan, data[1])
    assert events == [("answer", u) for u in range(1, 6)] + [("send", u) for u in range(1, 5)]
    for n in nodes:
        n.destroy_node()
