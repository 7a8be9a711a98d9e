"""``psp-ros swap-opponent`` replaces the opponent mid-match: no cycle is lost, and the
11 learners carry on.

The proof is a replay. The distributed match (PSP players learning against opp_a,
swapped to opp_b) must equal, bit for bit, a headless match in which opp_a plays until
the cycle the new opponent's node says it took over, opp_b (a fresh team on the
match's away stream, as the new node builds it) from then on, and the right team
stands still in the cycles the referee counted as its misses. Same score sequence and
final world, and every player's final theta and learner digest equal to the headless
learner's: a player that had lost or repeated a cycle, or a learner that had been
reset or had stopped, would differ.
"""

from __future__ import annotations

import re
import subprocess
import time
from collections.abc import Callable

import pytest
from nodes_harness import (
    LEARNING,
    WorldWatcher,
    children_of,
    learning_psp,
    python_module,
    read_summary,
    wait_for,
)

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_away_team
from psp_ros.ros.status import read_final_statuses
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import N_PER_TEAM, Commands, WorldState
from psp_ros.sim.summary import compared, headless_summary
from psp_ros.teams import Team

SEED = 1
SWAP_AT = 400
DIAGNOSTICS_PERIOD_S = 1.0  # the referee's default diagnostics_period
AFTER_SWAP = 1500  # cycles the match must still play with the new opponent
# The swap lands some seconds after SWAP_AT (the diagnostics wait, the swap command's
# start, the old node's stop): 2,000-4,500 cycles later at 700-1,100 cycles/s. A
# fixed length keeps the match replayable; it is checked to leave AFTER_SWAP.
MAX_CYCLES = 9000


class SwappedOpponent:
    """The right team as the referee saw it: ``first`` before ``from_cycle``, then
    ``second``; each acts on every cycle it is up for, and a cycle the referee counted
    as the right team's miss gets no-ops instead (what the referee steps with)."""

    def __init__(self, first: Team, second: Team, from_cycle: int,
                 missed: set[int]) -> None:
        self.first, self.second = first, second
        self.name = f"{first.name}, then {second.name}"
        self.from_cycle = from_cycle
        self.missed = missed
        self.idle = Commands.idle(N_PER_TEAM)

    def act(self, state: WorldState) -> Commands:
        team = self.first if state.cycle < self.from_cycle else self.second
        commands = team.act(state)
        return self.idle if state.cycle in self.missed else commands


def replay(from_cycle: int, gaps: list[list[int]]) -> tuple[Match, list[float]]:
    """The headless match of the swapped distributed one, and theta at the swap."""
    cfg = load_sim_config()
    match = Match(learning_psp(cfg), "opp_a", cfg, SEED)
    missed = {c for first, last in gaps for c in range(first, last + 1)}
    match.away = SwappedOpponent(match.away, make_away_team("opp_b", cfg, SEED),
                                 from_cycle, missed)
    match.run(from_cycle)
    at_swap = [float(w) for w in match.home.chooser.theta]
    match.run(MAX_CYCLES - from_cycle)
    return match, at_swap


@pytest.mark.ros
def test_swap_opponent_mid_match(launch: Callable, ros_env: dict[str, str]) -> None:
    watcher = WorldWatcher(int(ros_env["ROS_DOMAIN_ID"]))
    try:
        # The default lockstep wait (60 s) covers the new opponent's start: the match
        # waits for it. (A short one would leave the right team absent, playing no-ops
        # at full speed, until the new node answers; counted, and replayed below too.)
        launcher, run_dir = launch(home="psp", away="opp_a", seed=SEED,
                                   max_cycles=MAX_CYCLES, players_per_process=11,
                                   learning=LEARNING)
        wait_for(lambda: watcher.cycles and watcher.cycles[-1] >= SWAP_AT, 90,
                 what=f"cycle {SWAP_AT}")
        # The launcher knows the match's cycle from the referee's /diagnostics, once a
        # second: a swap asked before the first has no cycle to be reported near.
        time.sleep(DIAGNOSTICS_PERIOD_S + 0.5)
        players_pid = children_of(run_dir)["players"]
        swap = subprocess.run(python_module("psp_ros.cli.main", "swap-opponent", "opp_b",
                                            "--timeout", "30"),
                              env=ros_env, capture_output=True, text=True, timeout=60)
        assert swap.returncode == 0, swap.stderr
        assert swap.stdout.strip() == "ok opp_b"
        swapped_by = watcher.cycles[-1]
        assert swapped_by + AFTER_SWAP <= MAX_CYCLES, \
            f"the swap landed at cycle {swapped_by}: raise MAX_CYCLES for this machine"
        assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    finally:
        watcher.close()

    summary = read_summary(run_dir)
    assert summary["time_over"] is True and summary["cycles"] == MAX_CYCLES
    # The players ran on through the swap: same process, never a missed cycle.
    assert children_of(run_dir)["players"] == players_pid
    assert summary["misses"]["left"] == {str(u): 0 for u in range(1, 12)}
    # The gap between the two opponents was covered by the lockstep wait.
    assert summary["misses"]["right"] == 0, summary["misses"]
    # What the goal-rate plot marks the swap by: the runs of cycles the opponent missed,
    # all after the swap was asked (none when the lockstep wait covered the new
    # opponent's start).
    gaps = summary["misses"]["right_gaps"]  # misses.right is their total length
    assert all(first > SWAP_AT for first, _ in gaps), gaps
    out = launcher.output()
    # "near cycle N" once the launcher has had the referee's /diagnostics (once a
    # second); on a loaded machine the swap can come before the first.
    assert "opponent swapped (asked at cycle " in out or "opponent swapped: opp_b" in out, out
    took_over = gaps[0][1] + 1 if gaps else None  # what the plot marks (swap_cycles)
    if took_over is not None:
        assert f"opponent opp_b played from cycle {took_over}\n" in out
    new_log = (run_dir / "opponent_2.log").read_text()
    assert "opponent opp_b ready" in new_log
    started = re.search(r"opponent opp_b plays from cycle (\d+)", new_log)
    assert started, new_log[-2000:]
    from_cycle = int(started.group(1))
    assert from_cycle > SWAP_AT, from_cycle
    if took_over is not None:  # it answered in time from there; its first may be late
        assert from_cycle <= took_over, (from_cycle, gaps)
    assert "opponent opp_a plays from cycle 0" in (run_dir / "opponent.log").read_text()

    # The replay: every cycle was played, by the players and their learners, once.
    match, theta_at_swap = replay(from_cycle, gaps)
    assert compared(summary) == compared(headless_summary(match))
    learner = match.home.chooser
    theta = [float(w) for w in learner.theta]
    assert theta != theta_at_swap, "theta did not move after the swap: a weak check"
    finals = read_final_statuses(run_dir)
    assert sorted(finals) == list(range(1, 12))
    for unum, final in finals.items():
        assert final.time_over is True and final.cycle == MAX_CYCLES, unum
        assert final.decision_index == learner.decisions, unum
        assert [w.hex() for w in final.theta] == [w.hex() for w in theta], unum
        assert final.digest == learner.state_digest(), unum

    # On the wire, to a monitor: the cycles in order, and the open cycle republished
    # while the referee waited for the new opponent (repeats come back to back). A
    # monitor is not a witness of loss: it reads a keep-last-50 history at up to
    # 1,100 cycles/s, and a monitor stalled longer than that misses samples without
    # slowing the match (docs/ros.md); the replay above is the check of loss.
    raw = watcher.cycles
    cycles = [c for i, c in enumerate(raw) if not (i > 0 and raw[i - 1] == c)]
    assert cycles == sorted(set(cycles)), "cycles not strictly increasing"
    repeated = {c for i, c in enumerate(raw) if i > 0 and raw[i - 1] == c}
    assert any(c > SWAP_AT for c in repeated), "the open cycle was not republished in the gap"
