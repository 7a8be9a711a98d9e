"""``psp-ros swap-opponent`` replaces the opponent mid-match; no cycle is lost."""

from __future__ import annotations

import signal
import subprocess
import time
from collections.abc import Callable

import pytest
from nodes_harness import WorldWatcher, children_of, python_module, read_summary, wait_for

# The match has no cycle limit: it is stopped by hand (SIGINT, as Ctrl-C) once it has
# played AFTER_SWAP cycles past the swap, so the swap lands inside the match at any
# machine speed (a fixed length was either too short for a loaded machine or, on a
# fast one, over before the swap).
SWAP_AT = 400
DIAGNOSTICS_PERIOD_S = 1.0  # the referee's default diagnostics_period
AFTER_SWAP = 1500


@pytest.mark.ros
def test_swap_opponent_mid_match(launch: Callable, ros_env: dict[str, str]) -> None:
    watcher = WorldWatcher(int(ros_env["ROS_DOMAIN_ID"]))
    try:
        launcher, run_dir = launch(max_cycles=0, players_per_process=11, away="opp_a",
                                   lockstep_timeout=2.0)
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
        # The match goes on with the new opponent, then is stopped by hand.
        wait_for(lambda: watcher.cycles[-1] >= swapped_by + AFTER_SWAP, 120,
                 what=f"cycle {swapped_by + AFTER_SWAP}, {AFTER_SWAP} after the swap")
        launcher.proc.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=60) == 128 + signal.SIGINT, launcher.output()[-3000:]
    finally:
        watcher.close()

    summary = read_summary(run_dir)
    children = children_of(run_dir)
    assert summary["time_over"] is False and summary["cycles"] >= swapped_by + AFTER_SWAP
    # The players ran on through the swap: same process, never a missed cycle.
    assert children["players"] == players_pid
    assert summary["misses"]["left"] == {str(u): 0 for u in range(1, 12)}
    # The gap between the two opponents was covered by the lockstep wait (counted).
    assert summary["misses"]["right"] < 60, summary["misses"]
    # What the goal-rate plot marks the swap by: the runs of cycles the opponent missed,
    # all after the swap was asked (none when the lockstep wait covered the new
    # opponent's start).
    gaps = summary["misses"]["right_gaps"]  # misses.right is their total length
    assert all(first > SWAP_AT for first, _ in gaps), gaps
    assert "opponent swapped near cycle " in launcher.output()
    took_over = gaps[0][1] + 1 if gaps else None  # what the plot marks (swap_cycles)
    if took_over is not None:
        assert f"opponent opp_b played from cycle {took_over}\n" in launcher.output()
    assert "opponent opp_b ready" in (run_dir / "opponent_2.log").read_text()
    # On the wire: every cycle in order, none lost. The referee republishes a cycle
    # it is still waiting on (cycle 0 before kick-off, the swap's gap): repeats of a
    # cycle come back to back, and one counts.
    raw = watcher.cycles
    cycles = [c for i, c in enumerate(raw) if not (i > 0 and raw[i - 1] == c)]
    assert cycles == sorted(set(cycles)), "cycles not strictly increasing"
    repeated = {c for i, c in enumerate(raw) if i > 0 and raw[i - 1] == c}
    assert any(c > SWAP_AT for c in repeated), "the open cycle was not republished in the gap"
    assert cycles[-1] >= swapped_by + AFTER_SWAP
    assert cycles == list(range(cycles[0], cycles[-1] + 1)), "a cycle was lost"
