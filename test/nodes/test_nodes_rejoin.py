"""Crashes survived bit for bit: a PSP player, the referee and the opponent, each killed
with SIGKILL mid-match (``PSP_ROS_CRASH_AT``: the node kills itself at the cycle given),
restarted by the launcher, come back from their own checkpoints and the referee's
history, and the match ends exactly as the uninterrupted headless one: the same goals
and final world, and every learner's final theta and digest."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
from nodes_harness import LEARNING, learning_psp, read_summary

from psp_ros.experiments.match import Match
from psp_ros.ros.checkpoints import CRASH_ENV
from psp_ros.ros.status import read_final_statuses
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import PlayMode
from psp_ros.sim.summary import compared, headless_summary

SEED = 1
CYCLES = 1500
EVERY = 200  # checkpoint period: catch-ups replay up to 200 cycles of history
SET_PIECES = {PlayMode.KICK_OFF_LEFT, PlayMode.KICK_OFF_RIGHT, PlayMode.GOAL_KICK_LEFT,
              PlayMode.GOAL_KICK_RIGHT, PlayMode.KICK_IN_LEFT, PlayMode.KICK_IN_RIGHT,
              PlayMode.CORNER_KICK_LEFT, PlayMode.CORNER_KICK_RIGHT}


def headless() -> tuple[Match, dict[str, int]]:
    """The uninterrupted match, and three cycles of it to crash at: one inside a plan,
    one right after a theta update, one during a set piece (none a checkpoint cycle)."""
    cfg = load_sim_config()
    match = Match(learning_psp(cfg), "opp_a", cfg, SEED)
    found: dict[str, int] = {}
    theta = tuple(match.home.chooser.theta)
    while match.state.cycle < CYCLES:
        cycle = match.state.cycle
        if cycle > 150 and cycle % EVERY and "plan" not in found and match.home.run is not None \
                and match.home.run.stage >= 0:
            found["plan"] = cycle
        if cycle > 150 and cycle % EVERY and "set_piece" not in found \
                and match.state.play_mode in SET_PIECES and cycle > found.get("plan", 0) + 50:
            found["set_piece"] = cycle
        match.run(1)
        if "theta" not in found and tuple(match.home.chooser.theta) != theta:
            found["theta"] = match.state.cycle + 1
    assert len(found) == 3, f"no crash cycle for {set(SET_PIECES) - set(found)}: {found}"
    return match, found


def check_equal(run_dir: Any, match: Match) -> dict[str, Any]:
    summary = read_summary(run_dir)
    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    assert compared(summary) == compared(headless_summary(match))
    learner = match.home.chooser
    assert any(float(w) != 0.0 for w in learner.theta), "theta never moved: a weak check"
    finals = read_final_statuses(run_dir)
    assert sorted(finals) == list(range(1, 12))
    for unum, final in finals.items():
        assert final.decision_index == learner.decisions, unum
        assert [w.hex() for w in final.theta] == [float(w).hex() for w in learner.theta], unum
        assert final.digest == learner.state_digest(), unum
    return summary


@pytest.mark.ros
def test_a_player_killed_three_times_rejoins_bit_identical(launch: Callable,
                                                            ros_env: dict[str, str]) -> None:
    match, at = headless()
    crashes = ",".join(f"player_3@{cycle}" for cycle in sorted(at.values()))
    ros_env[CRASH_ENV] = crashes
    launcher, run_dir = launch("launcher", home="psp", away="opp_a", seed=SEED,
                               max_cycles=CYCLES, players_per_process=1, learning=LEARNING,
                               checkpoint_every=EVERY, respawn=3)
    assert launcher.wait(timeout=400) == 0, launcher.output()[-3000:]
    out = launcher.output()
    assert out.count("player_3 was killed by SIGKILL") == 3, (crashes, out[-3000:])
    assert "player_3 started again (3 of 3)" in out
    check_equal(run_dir, match)
    log = (run_dir / "player_3.log").read_text()
    for cycle in at.values():  # each time from its checkpoint, through the history
        first = cycle - cycle % EVERY
        assert f"caught up: replayed cycles {first}..{cycle - 1}" in log, (cycle, log[-2000:])
    assert "11/11 players agree" in out


@pytest.mark.ros
def test_a_killed_referee_and_opponent_and_hung_players_resume(
        launch: Callable, ros_env: dict[str, str]) -> None:
    # The referee dies at 930, the opponent at 1111, and at 1300 the process of the 11
    # players hangs (SIGSTOP: alive, answering nothing) until the launcher restarts it.
    match, _ = headless()
    ros_env[CRASH_ENV] = "referee@930,opponent@1111,player_1@1300:stop"
    launcher, run_dir = launch("launcher", home="psp", away="opp_a", seed=SEED,
                               max_cycles=CYCLES, players_per_process=11, learning=LEARNING,
                               checkpoint_every=EVERY, restart_silent=4.0)
    assert launcher.wait(timeout=400) == 0, launcher.output()[-3000:]
    out = launcher.output()
    assert "referee was killed by SIGKILL" in out and "opponent was killed by SIGKILL" in out
    assert "referee started again from its latest checkpoint" in out
    summary = check_equal(run_dir, match)
    assert summary["resumed_from"] == 800  # the referee's last checkpoint before 930
    players = (run_dir / "players.log").read_text()
    assert players.count("the referee went back to cycle 800") == 11  # each learner
    opponent = (run_dir / "opponent.log").read_text()
    assert "caught up: replayed cycles 1000..1110" in opponent
    # The hang: named by the referee, restarted by the launcher, caught up.
    assert "player_1 has held up cycle 1300" in out and "restarting players" in out, out
    assert "players started again (1 of 2)" in out
    assert "player_1 has not answered cycle 1300" in (run_dir / "referee.log").read_text()
    assert players.count("caught up: replayed cycles 1200..1299") == 11
