"""A player node that crashes mid-match is started again and the match goes on."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable

import pytest
from nodes_harness import children_of, read_summary, wait_for

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

CYCLES = 1500


@pytest.mark.ros
def test_crashed_player_is_respawned_and_the_match_is_unchanged(launch: Callable) -> None:
    # Lockstep waits (up to 30 s) for the missing player while it starts again, and the
    # referee republishes the open cycle for it, so with a stateless brain
    # (non-planning) the match is the same as if nothing had happened: no miss at all.
    launcher, run_dir = launch(max_cycles=CYCLES, players_per_process=1, lockstep_timeout=30.0)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")
    victim = children_of(run_dir)["player_4"]
    os.kill(victim, signal.SIGSEGV)
    assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    assert "player_4 started again (1 of 2)" in launcher.output()
    assert children_of(run_dir)["player_4"] != victim
    # The crashed player's Fast DDS files (shared memory: LOCALHOST) are gone with it,
    # said to be its own.
    assert "that processes which died during the match had left; of this match's nodes, " \
           "player_4 (was killed by SIGSEGV)" in launcher.output(), launcher.output()[-3000:]
    summary = read_summary(run_dir)
    assert summary["time_over"] is True and summary["cycles"] == CYCLES
    assert summary["misses"]["total"] == 0, summary["misses"]
    match = Match("non-planning", "opp_a", load_sim_config(), 1)
    match.run(CYCLES)
    assert compared(summary) == compared(headless_summary(match))
