"""Ctrl-C of ``psp-ros experiment``: it stops at once, leaves no worker behind, keeps the
checkpoints, and says how to go on (a second Ctrl-C changes nothing)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CHECKPOINT_S = 180.0  # a first checkpointed window: generous, for a loaded machine
STOP_S = 60.0  # the experiment's exit after Ctrl-C


def wait_for_checkpoint(proc: subprocess.Popen, out: Path) -> None:
    """Until the experiment has checkpointed a first window (an AssertionError naming
    it, with the experiment's stderr, if it ends first or takes over CHECKPOINT_S)."""
    deadline = time.monotonic() + CHECKPOINT_S
    while not list((out / "checkpoints").glob("*.json")):
        if proc.poll() is not None:
            raise AssertionError(f"the experiment ended before its first checkpoint: "
                                 f"{proc.stderr.read()}")
        if time.monotonic() >= deadline:
            raise AssertionError(f"no checkpoint in {out / 'checkpoints'} after "
                                 f"{CHECKPOINT_S:g} s")
        time.sleep(0.1)


def group_members(pgid: int) -> list[int]:
    """Processes still alive in process group ``pgid`` (from /proc)."""
    alive = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == pgid and fields[0] != "Z":
                alive.append(int(entry.name))
    return alive


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("presses", [1, 2])
def test_ctrl_c_stops_the_experiment_and_its_workers_at_once(tmp_path, presses):
    out = tmp_path / "fig4"
    cmd = [sys.executable, "-m", "psp_ros.cli.main", "experiment", "fig4", "--hours", "2",
           "--seeds", "2", "--jobs", "2", "--window-minutes", "1", "--out", str(out),
           "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        wait_for_checkpoint(proc, out)
        for _ in range(presses):  # what a terminal does: SIGINT to the whole group
            os.killpg(proc.pid, signal.SIGINT)
            time.sleep(0.2)
        _, err = proc.communicate(timeout=STOP_S)
        # no worker left running (they may take a moment to go after the parent)
        deadline = time.monotonic() + 10
        while group_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = group_members(proc.pid)
    finally:
        if proc.poll() is None or group_members(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)  # the leader, or the workers it left
            proc.wait()
    assert left == [], f"workers still running after Ctrl-C: {left}"
    assert proc.returncode == 130, err
    assert f"interrupted; the finished runs and the unfinished ones' checkpoints are in " \
           f"{out}/: run the same command again to go on" in err
    assert "Traceback" not in err
    assert list((out / "checkpoints").glob("*.json"))
    assert not (out / "runs").exists() or not list((out / "runs").glob("*.json"))


def run_results(out: Path) -> dict[str, dict]:
    """The stored runs of an experiment folder, without their wall-clock times."""
    results = {}
    for path in sorted((out / "runs").glob("*.json")):
        data = json.loads(path.read_text())
        data.pop("wall_seconds")
        results[path.name] = data
    return results


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_same_command_after_ctrl_c_finishes_the_experiment_as_if_never_stopped(
        tmp_path):
    # What the interrupt message tells the user to do, through the CLI: interrupted
    # after its first checkpoint, the command run again ends as an uninterrupted run.
    def command(out: Path) -> list[str]:
        return [sys.executable, "-m", "psp_ros.cli.main", "experiment", "fig4", "--hours",
                "0.25", "--seeds", "1", "--jobs", "1", "--window-minutes", "1", "--out",
                str(out), "--quiet"]

    stopped = tmp_path / "stopped"
    proc = subprocess.Popen(command(stopped), start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        wait_for_checkpoint(proc, stopped)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=STOP_S)
    finally:
        if proc.poll() is None or group_members(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert list((stopped / "checkpoints").glob("*.json")), "stopped after the run ended"

    again = subprocess.run(command(stopped), capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    whole = subprocess.run(command(tmp_path / "whole"), capture_output=True, text=True,
                           timeout=300)
    assert whole.returncode == 0, whole.stderr
    assert not list((stopped / "checkpoints").glob("*.json"))  # used, then removed
    resumed = run_results(stopped)
    assert sorted(resumed) == ["non-planning_seed1.json", "random-plans_seed1.json"]
    assert resumed == run_results(tmp_path / "whole")
    assert (stopped / "curves.csv").read_text() == (tmp_path / "whole" / "curves.csv").read_text()
