"""``psp-ros bench soak`` on a short real match: every node process is sampled, the
20 % mark and the end come from the referee's cycles, the last line is the JSON."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes_harness import python_module

CYCLES = 4000


@pytest.mark.ros
def test_a_short_soak_samples_every_node_process(spawn: Callable, tmp_path: Path) -> None:
    run_dir = tmp_path / "soak"
    # The players in one process (3 node processes): the cheapest graph; samples every
    # 0.5 s, so that even a fast machine gives several between the mark and the end.
    proc = spawn("soak", python_module(
        "psp_ros.cli.main", "bench", "soak", "--cycles", str(CYCLES), "--players-per-process",
        "11", "--sample-every", "0.5", "--progress-every", "5", "--run-dir", str(run_dir)),
        run_dir=run_dir)
    assert proc.wait(timeout=300) == 0, proc.output()[-3000:]
    out = proc.output()
    assert "Traceback" not in out
    result = json.loads(out.strip().splitlines()[-1])
    assert result["bench"] == "soak" and result["cycles"] == CYCLES
    assert result["misses"] == 0
    assert list(result["processes"]) == ["referee", "players", "opponent", "launcher"]
    assert result["mark_by"] == "cycle"
    assert CYCLES / 5 <= result["mark_cycle"] < result["end_cycle"] < CYCLES
    for name, p in result["processes"].items():
        assert p["rss_kb_mark"] > 10_000 and p["fds_mark"] > 3, name
        assert p["restarted"] is False, name
    assert isinstance(result["all_under_goal"], bool)
    assert result["ok"] == (result["all_under_goal"] and result["misses"] == 0)
    lines = (run_dir / "soak_samples.jsonl").read_text().splitlines()
    assert len(lines) == result["samples"] >= 3
    assert "soak: cycle " in out  # progress on stderr
