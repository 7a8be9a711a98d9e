"""However the launcher ends, none of its node processes outlives it."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes_harness import alive, children_of, wait_for


@pytest.mark.ros
@pytest.mark.parametrize(("sig", "players_per_process", "expected_children"), [
    pytest.param(signal.SIGKILL, 1, 13, id="sigkill-13-processes"),
    pytest.param(signal.SIGTERM, 11, 3, id="sigterm"),
    pytest.param(signal.SIGINT, 11, 3, id="sigint"),
])
def test_killed_launcher_leaves_no_orphan(launch: Callable, sig: signal.Signals,
                                          players_per_process: int,
                                          expected_children: int) -> None:
    launcher, run_dir = launch(max_cycles=0, players_per_process=players_per_process)
    children = wait_for(lambda: len(children_of(run_dir)) == expected_children
                        and children_of(run_dir), 60, what="all children started")
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")
    assert all(alive(pid) for pid in children.values())
    # The nodes the referee wakes run under SCHED_BATCH, every thread of them (the
    # match file's default node_scheduling); the referee under the normal policy.
    for name, pid in children.items():
        want = os.SCHED_OTHER if name == "referee" else os.SCHED_BATCH
        threads = [int(t) for t in os.listdir(f"/proc/{pid}/task")]
        assert {os.sched_getscheduler(t) for t in threads} == {want}, name

    launcher.proc.send_signal(sig)

    rc = launcher.wait(timeout=30)
    assert rc == (-signal.SIGKILL if sig == signal.SIGKILL else 128 + sig)
    wait_for(lambda: not any(alive(pid) for pid in children.values()), 20,
             raise_on_timeout=False)
    left = {name: pid for name, pid in children.items() if alive(pid)}
    assert not left, f"alive 20 s after the launcher's {sig.name}: " + "; ".join(
        describe(name, pid, run_dir) for name, pid in left.items())


def describe(name: str, pid: int, run_dir: Path) -> str:
    """What a process left alive is doing: its state, where it waits, its log's end."""
    proc = Path(f"/proc/{pid}")
    try:
        state = (proc / "stat").read_text().rsplit(")", 1)[1].split()[0]
        wchan = (proc / "wchan").read_text()
        threads = len(list((proc / "task").iterdir()))
    except OSError:
        return f"{name} ({pid}) gone"
    log = run_dir / f"{name}.log"
    tail = log.read_text(errors="replace").splitlines()[-3:] if log.exists() else []
    return (f"{name} ({pid}) state {state}, wchan {wchan or '-'}, {threads} threads, "
            f"log ends {tail}")
