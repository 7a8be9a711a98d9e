"""A second match started in the same ROS domain is refused, with a message, before it
starts anything; the first goes on, untouched."""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest
from nodes_harness import read_summary, wait_for

from psp_ros.cli.launch import _ANOTHER_MATCH_WINDOW_S as ANOTHER_MATCH_WINDOW_S
from psp_ros.experiments.match import Match
from psp_ros.ros.summary import COMPARED_KEYS, headless_summary
from psp_ros.sim.config import load_sim_config

# The first match must still run when the second launcher looks (up to ~35 s after the
# first started). 12,000 cycles did at 300 cycles/s; with 11 players in one process
# the match now runs at 450-650, and it had ended. 30,000: 46 s even at 650.
CYCLES = 30000


@pytest.mark.ros
def test_a_second_match_in_the_same_domain_is_refused(launch: Callable) -> None:
    started = time.monotonic()
    first, first_dir = launch("first", max_cycles=CYCLES, players_per_process=11)
    referee_log = first_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off of the first match")
    # A launcher only looks for another match in its first seconds: the first one is
    # past that when the second starts (two started together would both stop).
    time.sleep(max(0.0, ANOTHER_MATCH_WINDOW_S + 1.0 - (time.monotonic() - started)))
    assert first.proc.poll() is None, "the first match ended before the second started"

    second, _ = launch("second", max_cycles=CYCLES, players_per_process=11)
    code = second.wait(timeout=90)
    assert first.proc.poll() is None, "the first match ended before the second looked"
    assert code == 1, second.output()[-3000:]
    out = second.output()
    assert "another psp_ros match is running in ROS_DOMAIN_ID" in out
    assert "nothing was started" in out  # refused before any of its nodes could answer
    assert "Traceback" not in out

    # The first match never stopped for the newcomer, and its result is unchanged: the
    # newcomer sent it nothing (before session 9 its players answered the first match's
    # world states for a few seconds, racing its own players).
    assert first.wait(timeout=240) == 0, first.output()[-3000:]
    summary = read_summary(first_dir)
    assert summary["time_over"] is True and summary["cycles"] == CYCLES
    assert summary["misses"]["total"] == 0
    assert {k: v for k, v in summary["dropped"].items() if v} == {}
    match = Match("non-planning", "opp_a", load_sim_config(), 1)
    match.run(CYCLES)
    assert {k: summary[k] for k in COMPARED_KEYS} == headless_summary(match)
