"""Ctrl-C of ``psp-ros experiment``: it stops at once, leaves no worker behind, keeps the
checkpoints, and says how to go on (a second Ctrl-C changes nothing)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest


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
        deadline = time.monotonic() + 60  # until a first window is checkpointed
        while not list((out / "checkpoints").glob("*.json")):
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.1)
        for _ in range(presses):  # what a terminal does: SIGINT to the whole group
            os.killpg(proc.pid, signal.SIGINT)
            time.sleep(0.2)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    assert f"interrupted; the finished runs and the unfinished ones' checkpoints are in " \
           f"{out}/: run the same command again to go on" in err
    assert "Traceback" not in err
    time.sleep(0.5)
    assert group_members(proc.pid) == []  # no worker left running
    assert list((out / "checkpoints").glob("*.json"))
    assert not (out / "runs").exists() or not list((out / "runs").glob("*.json"))
