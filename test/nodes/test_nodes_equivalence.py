"""A distributed lockstep match plays the headless match of the same seed, bit for bit."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from nodes_harness import read_summary

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

CYCLES = 3000


@pytest.mark.ros
@pytest.mark.parametrize(("players_per_process", "seed", "away"), [
    pytest.param(1, 1, "opp_a", id="13-processes"),
    pytest.param(11, 3, "opp_b", id="players-in-one-process"),
])
def test_distributed_match_equals_headless(launch: Callable, players_per_process: int,
                                           seed: int, away: str) -> None:
    # A generous lockstep time-out: any miss would (rightly) change the match.
    launcher, run_dir = launch(seed=seed, away=away, max_cycles=CYCLES,
                               players_per_process=players_per_process,
                               lockstep_timeout=10.0)
    rc = launcher.wait(timeout=240)
    assert rc == 0, launcher.output()[-3000:]
    summary = read_summary(run_dir)

    match = Match("non-planning", away, load_sim_config(), seed)
    match.run(CYCLES)
    expected = compared(headless_summary(match))

    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    assert compared(summary) == expected
    assert summary["goals"], "a match with no goal proves little: pick another seed"
