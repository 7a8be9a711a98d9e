"""One node process the launcher started, how it ended, and stopping process groups.

Every child leads its own process group (``start_new_session``), so a signal to the
group reaches whatever the node started too. A stop sends SIGINT, then SIGTERM, then
SIGKILL to each running child's group, each after a bounded wait.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Child:
    """One node process the launcher started; it leads its own process group."""

    name: str
    proc: subprocess.Popen[bytes]
    log_path: Path
    command: list[str]  # how it was started (to start it again)
    reported: bool = False  # its unexpected exit has been reported
    respawns: int = 0
    started_at: float = field(default_factory=time.monotonic)  # of its current process

    def age(self) -> float:
        """Seconds since its current process was started."""
        return time.monotonic() - self.started_at

    @property
    def pid(self) -> int:
        return self.proc.pid

    def running(self) -> bool:
        return self.proc.poll() is None


def exit_text(code: int, log_path: Path) -> str:
    """How a node's process ended: "was killed by SIGKILL", or "exited with code N: <the
    last line of its log>" (what a node that stopped said last)."""
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"was killed by {name}"
    return f"exited with code {code}{last_words(log_path)}"


def last_words(log_path: Path, limit: int = 300) -> str:
    """": <the last line of a node's log>" (what a node that stopped said last), or ""."""
    try:
        with log_path.open("rb") as log:
            log.seek(max(0, log.seek(0, os.SEEK_END) - 4096))
            lines = log.read().decode(errors="replace").splitlines()
    except OSError:
        return ""
    last = next((line.strip() for line in reversed(lines) if line.strip()), "")
    return f": {last[:limit]}" if last else ""


def signal_group(child: Child, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(child.pid, sig)  # start_new_session: pgid == pid


def stop_children(children: list[Child], sigint_timeout: float = 5.0,
                  sigterm_timeout: float = 3.0, kill_timeout: float = 3.0) -> None:
    """SIGINT, then SIGTERM, then SIGKILL to every running child's group; bounded waits."""
    for sig, timeout in ((signal.SIGINT, sigint_timeout), (signal.SIGTERM, sigterm_timeout),
                         (signal.SIGKILL, kill_timeout)):
        alive = [c for c in children if c.running()]
        if not alive:
            break
        for c in alive:
            signal_group(c, sig)
        deadline = time.monotonic() + timeout
        for c in alive:
            with contextlib.suppress(subprocess.TimeoutExpired):
                c.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
    for c in children:  # the group may hold grandchildren: make sure none is left
        signal_group(c, signal.SIGKILL)


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (a zombie, which its parent has not reaped yet,
    does not: it holds no more sockets, files or DDS participants)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        return not Path(f"/proc/{pid}/stat").read_text().split(") ", 1)[1].startswith("Z")
    except (OSError, IndexError):
        return True
