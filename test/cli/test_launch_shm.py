"""What the launcher says of the shared-memory files it removes: whose they were.

The files name no process. Those already there when a match starts are earlier
processes'; those left at its end are of the match's nodes that did not close their
participant, if any did not, and else of processes outside the match: "processes which
died" after a match in which every node exited normally was wrong (issue 31)."""

from __future__ import annotations

import io
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from psp_ros.launch.config import load_match_config
from psp_ros.launch.processes import Child
from psp_ros.launch.supervisor import Launcher
from psp_ros.ros.runtime import TEARDOWN_CUT

LEFT = ("fastdds_0123456789abcdef", "fastdds_0123456789abcdef_el", "fastdds_port7411",
        "sem.fastdds_port7411_mutex")


@pytest.fixture
def shm_dir(tmp_path: Path) -> Path:
    d = tmp_path / "shm"
    d.mkdir()
    return d


def leave_files(shm_dir: Path) -> None:
    """Fast DDS files no process holds, as a killed one leaves them."""
    for name in LEFT:
        (shm_dir / name).write_bytes(b"\0" * 64)


def launcher(tmp_path: Path, shm_dir: Path) -> tuple[Launcher, io.StringIO]:
    out = io.StringIO()
    return Launcher(load_match_config(None), tmp_path / "run", out=out, status_stream=None,
                    shm_dir=shm_dir), out


def ended_child(tmp_path: Path, name: str, code: str = "pass", log: str = "",
                kill: bool = False) -> Child:
    """A node process that has ended: with ``code``'s exit, or killed by SIGKILL."""
    log_path = tmp_path / f"{name}.log"
    log_path.write_text(log)
    argv = [sys.executable, "-c", "import time; time.sleep(60)" if kill else code]
    proc = subprocess.Popen(argv)
    if kill:
        proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    return Child(name, proc, log_path, argv)


def test_files_there_before_the_match_are_said_to_be_earlier_processes(
        tmp_path: Path, shm_dir: Path) -> None:
    leave_files(shm_dir)
    la, out = launcher(tmp_path, shm_dir)
    la.remove_shm_leftovers(before=True)
    assert out.getvalue() == (f"shared memory: removed 4 files in {shm_dir} that processes "
                              f"which ended before this match had left (killed or crashed, "
                              f"without closing their DDS participant)\n")
    assert list(shm_dir.iterdir()) == []
    # a match whose nodes all exited normally then leaves none: nothing to say at its end
    la.children = {"referee": ended_child(tmp_path, "referee")}
    la.remove_shm_leftovers()
    assert out.getvalue().count("\n") == 1


def test_files_left_while_every_node_exited_normally_are_not_the_matchs(
        tmp_path: Path, shm_dir: Path) -> None:
    la, out = launcher(tmp_path, shm_dir)
    la.children = {"referee": ended_child(tmp_path, "referee"),
                   "player_3": ended_child(tmp_path, "player_3", "raise SystemExit(1)")}
    leave_files(shm_dir)  # by something else while the match ran
    la.remove_shm_leftovers()
    said = out.getvalue()
    assert "processes which died" not in said
    assert said == (f"shared memory: removed 4 files in {shm_dir} that processes outside "
                    f"this match left during it (killed or crashed, without closing their "
                    f"DDS participant: a psp-ros command stopped with kill -9, say); every "
                    f"node of this match closed its own\n")
    assert list(shm_dir.iterdir()) == []


def test_files_left_by_nodes_that_did_not_close_their_participant_name_them(
        tmp_path: Path, shm_dir: Path) -> None:
    la, out = launcher(tmp_path, shm_dir)
    crashed = ended_child(tmp_path, "player_3", kill=True)
    la._retired.append(crashed)  # crashed, then started again
    la.children = {
        "player_3": ended_child(tmp_path, "player_3"),
        "referee": ended_child(tmp_path, "referee", log=f"psp-ros-referee: {TEARDOWN_CUT} "
                               f"after 8 s: exiting without it\n"),
        "opponent": ended_child(tmp_path, "opponent", "raise SystemExit(130)"),
        "player_4": ended_child(tmp_path, "player_4", "raise SystemExit(2)"),
    }
    leave_files(shm_dir)
    la.remove_shm_leftovers()
    assert out.getvalue() == (
        f"shared memory: removed 4 files in {shm_dir} that processes which died during the "
        f"match had left; of this match's nodes, player_3 (was killed by SIGKILL), referee "
        f"(its middleware's teardown was cut short), opponent (ended at once with code "
        f"130)\n")
