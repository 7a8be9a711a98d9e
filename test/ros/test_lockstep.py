"""The referee's lockstep protocol, with a fake clock and no ROS graph.

Each rule of psp_ros/ros/lockstep.py: when a cycle is complete, what a deadline does,
what is republished and when, what counts as a repeat, a drop (by reason) or a miss.
"""

from __future__ import annotations

import pytest

from psp_ros.ros.lockstep import DROP_REASONS, Lockstep, Receipt, Tick
from psp_ros.sim.state import CommandKind, Side

LEFT, RIGHT = int(Side.LEFT), int(Side.RIGHT)
DASH = int(CommandKind.DASH)


def protocol(unums=(1, 2), opponent: bool = True, **kw) -> Lockstep:
    options = {"timeout": 1.0, "republish_after": 0.5, "startup_timeout": 10.0, "now": 0.0}
    return Lockstep(unums, opponent, **{**options, **kw})


def started(unums=(1, 2), opponent: bool = True, **kw) -> Lockstep:
    """A protocol past its kick-off, cycle 1 open at time 0."""
    p = protocol(unums, opponent, **kw)
    p.open(0, 0.0)
    for unum in unums:
        p.player_command(unum, LEFT, unum, 0, DASH, 1.0, 0.0)
    if opponent:
        p.team_command(RIGHT, 0, team_rows())
    p.kick_off()
    p.close()
    p.open(1, 0.0)
    return p


def team_rows(power: float = 30.0) -> list[tuple]:
    return [(0, RIGHT, u, DASH, power, 0.5) for u in range(1, 12)]


def test_the_cycle_is_due_once_every_expected_node_has_answered():
    p = started()
    assert not p.due and p.missing == 3
    assert p.player_command(1, LEFT, 1, 1, DASH, 50.0, 0.25) is Receipt.ACCEPTED
    assert p.team_command(RIGHT, 1, team_rows()) is Receipt.ACCEPTED
    assert not p.due and p.missing_names() == ["player_2"]
    assert p.player_command(2, LEFT, 2, 1, DASH, 10.0, 0.0) is Receipt.ACCEPTED
    assert p.due
    commands = p.close()
    assert (commands.kind[0], commands.power[0], commands.direction[0]) == (DASH, 50.0, 0.25)
    assert commands.kind[2] == 0  # player 3 is not controlled: a no-op
    assert list(commands.power[11:]) == [30.0] * 11
    assert p.counters()["misses"]["total"] == 0 and p.missed_cycles == 0


def test_a_deadline_closes_the_cycle_with_a_miss_for_each_missing_node():
    p = started()
    p.player_command(1, LEFT, 1, 1, DASH, 50.0, 0.0)
    assert not p.deadline(0.5)  # not yet
    assert p.deadline(1.0 - 1e-4)  # a timer a hair early still ends the wait
    commands = p.close()
    assert commands.kind[1] == 0  # the missing player stands still
    misses = p.counters()["misses"]
    assert misses["left"]["2"] == 1 and misses["left"]["1"] == 0
    assert misses["right"] == 1 and misses["right_gaps"] == [[1, 1]]
    assert misses["total"] == 2 and misses["cycles"] == 1
    assert not p.deadline(5.0)  # closed: a stale timer event does nothing


def test_the_opponents_missed_cycles_are_gaps_of_consecutive_cycles():
    p = started(unums=(1,))
    for cycle in (1, 2, 3, 5):
        p.open(cycle, 0.0)
        p.player_command(1, LEFT, 1, cycle, DASH, 1.0, 0.0)
        p.close()
    assert p.right_gaps == [[1, 3], [5, 5]]
    assert p.counters()["misses"]["right"] == 4 and p.missed_cycles == 4


def test_start_up_republishes_cycle_0_until_every_node_answered_or_the_time_is_out():
    p = protocol()
    p.open(0, 0.0)
    assert p.tick(0.25) is Tick.REPUBLISH
    p.player_command(1, LEFT, 1, 0, DASH, 1.0, 0.0)
    p.player_command(2, LEFT, 2, 0, DASH, 1.0, 0.0)
    p.team_command(RIGHT, 0, team_rows())
    assert p.complete and not p.due  # complete, but the node decides the kick-off
    assert p.tick(0.5, ready=False) is Tick.REPUBLISH  # e.g. the recorder is not there yet
    assert p.tick(0.75) is Tick.KICK_OFF
    late = protocol()
    late.open(0, 0.0)
    assert late.tick(9.9) is Tick.REPUBLISH
    assert late.tick(10.0) is Tick.KICK_OFF and late.missing == 3


def test_an_open_cycle_is_republished_every_republish_after_seconds():
    p = started()
    assert p.tick(0.4) is Tick.NOTHING
    assert p.tick(0.5) is Tick.REPUBLISH
    assert p.tick(0.7) is Tick.NOTHING  # counted from the last republish
    assert p.tick(1.0) is Tick.REPUBLISH
    p.close()
    assert p.tick(5.0) is Tick.NOTHING  # nothing open


def test_answers_to_a_republished_cycle_are_repeats_not_drops():
    p = protocol(unums=(1, 2), opponent=False)
    p.open(0, 0.0)
    p.player_command(1, LEFT, 1, 0, DASH, 1.0, 0.0)
    assert p.tick(0.25) is Tick.REPUBLISH
    assert p.player_command(1, LEFT, 1, 0, DASH, 1.0, 0.0) is Receipt.REPEAT  # again
    p.player_command(2, LEFT, 2, 0, DASH, 1.0, 0.0)
    p.kick_off()
    p.close()
    p.open(1, 0.0)
    assert p.player_command(1, LEFT, 1, 0, DASH, 1.0, 0.0) is Receipt.REPEAT  # late
    p.player_command(1, LEFT, 1, 1, DASH, 1.0, 0.0)
    assert p.player_command(1, LEFT, 1, 1, DASH, 1.0, 0.0) is Receipt.DROPPED
    assert p.last_drop == "duplicate"  # cycle 1 was never republished
    p.player_command(2, LEFT, 2, 1, DASH, 1.0, 0.0)
    p.close()
    p.open(2, 0.0)
    assert p.player_command(2, LEFT, 2, 1, DASH, 1.0, 0.0) is Receipt.DROPPED
    assert p.last_drop == "stale_cycle"
    assert p.repeats == 2
    assert {k: v for k, v in p.dropped.items() if v} == {"duplicate": 1, "stale_cycle": 1}


@pytest.mark.parametrize(("args", "reason"), [
    ((1, RIGHT, 1, 1), "wrong_side"),
    ((1, LEFT, 2, 1), "unknown_unum"),  # player 2's number on player 1's topic
    ((3, LEFT, 3, 1), "not_controlled"),
    ((1, LEFT, 1, 0), "stale_cycle"),
    ((1, LEFT, 1, 2), "future_cycle"),
])
def test_a_command_from_the_wrong_place_is_dropped_by_reason(args, reason):
    p = started()
    assert p.player_command(*args, DASH, 1.0, 0.0) is Receipt.DROPPED
    assert p.last_drop == reason and p.dropped[reason] == 1
    assert sum(p.dropped.values()) == 1 and p.missing == 3  # nothing held


def test_team_commands_from_the_wrong_side_or_unexpected_are_dropped():
    p = started()
    assert p.team_command(LEFT, 1, team_rows()) is Receipt.DROPPED
    assert p.last_drop == "wrong_side"
    none = started(opponent=False)
    assert none.team_command(RIGHT, 1, team_rows()) is Receipt.DROPPED
    assert none.last_drop == "not_controlled"
    p.team_command(RIGHT, 1, team_rows())
    assert p.team_command(RIGHT, 1, team_rows()) is Receipt.DROPPED
    assert p.last_drop == "duplicate"


def test_an_unknown_kind_byte_is_kept_as_a_kind_the_step_rejects():
    p = started()
    p.player_command(1, LEFT, 1, 1, 200, 1.0, 0.0)
    assert p.commands.kind[0] == -1


def test_malformed_messages_are_counted():
    p = started()
    assert p.malformed() is Receipt.DROPPED
    assert p.dropped["malformed"] == 1 and set(p.dropped) == set(DROP_REASONS)


def test_real_time_mode_never_asks_for_a_step():
    p = started(lockstep=False)
    for unum in (1, 2):
        p.player_command(unum, LEFT, unum, 1, DASH, 1.0, 0.0)
    p.team_command(RIGHT, 1, team_rows())
    assert p.complete and not p.due and not p.deadline(100.0)
    assert p.tick(100.0) is Tick.NOTHING


@pytest.mark.parametrize(("kw", "message"), [
    ({"unums": (0, 1)}, "uniform numbers [0] are not in 1..11"),
    ({"timeout": 0.0}, "timeout must be > 0 s"),
    ({"startup_timeout": -1.0}, "startup_timeout must be >= 0 s"),
    ({"republish_after": 0.0}, "republish_after must be > 0 s"),
])
def test_bad_settings_are_refused_with_their_name(kw, message):
    unums = kw.pop("unums", (1,))
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        protocol(unums, **kw)


def test_a_node_that_let_the_timeout_pass_is_not_waited_for_until_it_answers_again():
    p = started()
    p.player_command(1, LEFT, 1, 1, DASH, 50.0, 0.0)
    p.team_command(RIGHT, 1, team_rows())
    assert p.deadline(1.0)
    p.close()  # player 2 missed cycle 1: absent
    assert p.absent_names() == ["player_2"]
    p.open(2, 1.0)
    assert p.missing == 2  # player 1 and the opponent; not player 2
    p.player_command(1, LEFT, 1, 2, DASH, 50.0, 0.0)
    p.team_command(RIGHT, 2, team_rows())
    assert p.due  # at once, without player 2's command ...
    p.close()
    assert p.counters()["misses"]["left"]["2"] == 2  # ... but its miss is counted
    p.open(3, 1.1)
    assert p.player_command(2, LEFT, 2, 3, DASH, 50.0, 0.0) is Receipt.ACCEPTED
    assert p.missing == 2 and p.absent_names() == []  # back: waited for again
    p.player_command(1, LEFT, 1, 3, DASH, 50.0, 0.0)
    p.team_command(RIGHT, 3, team_rows())
    assert p.due
    p.close()
    assert p.counters()["misses"]["left"]["2"] == 2 and p.missed_cycles == 2


def test_an_absent_opponent_gets_one_gap_and_no_wait():
    p = started(unums=(1,))
    p.player_command(1, LEFT, 1, 1, DASH, 50.0, 0.0)
    p.deadline(1.0)
    p.close()
    for cycle in (2, 3):
        p.open(cycle, 1.0)
        p.player_command(1, LEFT, 1, cycle, DASH, 50.0, 0.0)
        assert p.due
        p.close()
    assert p.counters()["misses"]["right_gaps"] == [[1, 3]]
    assert p.absent_names() == ["opponent"]


def test_nodes_missing_at_kick_off_are_absent_and_the_match_starts_at_once():
    p = protocol(startup_timeout=2.0)
    p.open(0, 0.0)
    p.player_command(1, LEFT, 1, 0, DASH, 1.0, 0.0)
    assert p.tick(2.0) is Tick.KICK_OFF
    p.kick_off()
    assert p.absent_names() == ["player_2", "opponent"] and p.missing == 0
    p.close()
    p.open(1, 2.0)
    assert p.missing == 1  # player 1 only


def test_silent_names_the_nodes_a_cycle_has_waited_for_long_enough():
    p = started(timeout=30.0)
    assert p.silent(4.9, after=5.0) == {}
    p.player_command(1, LEFT, 1, 1, DASH, 50.0, 0.0)
    assert p.tick(0.6) is Tick.REPUBLISH  # a republish does not restart the count
    assert p.silent(6.0, after=5.0) == {"player_2": 6.0, "opponent": 6.0}
    p.close()
    assert p.silent(7.0, after=5.0) == {}  # no cycle open: nobody holds it up
    before = protocol()
    before.open(0, 0.0)
    assert before.silent(100.0, after=5.0) == {}  # still starting: not silent


def test_the_counters_a_checkpoint_keeps_come_back():
    p = started()
    p.deadline(1.0)
    p.close()
    p.dropped["duplicate"] = 4
    q = protocol()
    q.restore_counters(p.saved_counters())
    assert q.counters() == p.counters()


# --- the responders' side ---------------------------------------------------------------
from psp_ros.ros.lockstep import Reply, Step, responder_step  # noqa: E402


@pytest.mark.parametrize(("cycle", "last", "checkpoints", "expected"), [
    (0, -1, None, Step(Reply.PLAY)),  # the start
    (8, 7, None, Step(Reply.PLAY)),  # in step
    (7, 7, None, Step(Reply.REPEAT)),  # republished
    (5, 7, None, Step(Reply.IGNORE)),  # older
    (640, -1, None, Step(Reply.PLAY)),  # no checkpoints kept: plays on from here
    (640, -1, [], Step(Reply.PLAY)),  # never played this match (a swapped-in opponent)
    (640, -1, [0, 500], Step(Reply.CATCH_UP, checkpoint=500, first=500)),  # restarted
    (500, -1, [0, 500], Step(Reply.LOAD, checkpoint=500)),  # restarted at a checkpoint
    (640, -1, [0, 500, 1000], Step(Reply.CATCH_UP, checkpoint=500, first=500)),
    (650, 640, [0, 500], Step(Reply.CATCH_UP, first=641)),  # a gap in a running node
    (500, 930, [0, 500], Step(Reply.LOAD, checkpoint=500)),  # the referee resumed at 500
    (400, 930, [0, 500], Step(Reply.IGNORE)),  # ... at a cycle it has no checkpoint of
    (8, 7, [0], Step(Reply.PLAY)),
])
def test_how_a_responder_meets_a_world_state(cycle, last, checkpoints, expected):
    assert responder_step(cycle, last, checkpoints=checkpoints) == expected


def test_a_responder_catching_up_ignores_every_state():
    assert responder_step(641, 640, catching_up=True) == Step(Reply.IGNORE)
