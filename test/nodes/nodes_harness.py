"""Helpers for the tests that run the distributed match as real processes.

Domain ids come from test/ros_domains.py, shared with test/ros, so the two suites
never share a domain. Every wait here is bounded.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

STOP_TIMEOUT_S = 5.0
# The learner settings of the node tests whose players learn: config/learning.yaml
# updates theta every 3000 cycles, once in a 3000-cycle match; every 300 cycles it
# moves ten times or more in these matches, a real check of the learners.
LEARNING = {"update_every": 300, "step_size": 3000.0}




@dataclass
class Proc:
    """A child process leading its own session; output in ``log_path``."""

    name: str
    proc: subprocess.Popen[bytes]
    log_path: Path

    @property
    def pid(self) -> int:
        return self.proc.pid

    def output(self) -> str:
        return self.log_path.read_text(errors="replace") if self.log_path.exists() else ""

    def wait(self, timeout: float) -> int:
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{self.name} still running after {timeout} s:\n"
                                 f"{self.output()[-4000:]}") from None


def stop_group(pid: int, proc: subprocess.Popen[bytes] | None = None) -> None:
    """SIGTERM then SIGKILL to process group ``pid`` (a session leader), bounded."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if proc is not None and proc.poll() is not None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)  # leftovers of the group, if any
            return
        try:
            os.killpg(pid, sig)
        except (ProcessLookupError, PermissionError):
            return
        if proc is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=STOP_TIMEOUT_S)
        else:
            wait_for(lambda: not alive(pid), STOP_TIMEOUT_S, raise_on_timeout=False)


def alive(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


def wait_for(predicate: Callable[[], Any], timeout: float, interval: float = 0.1,
             what: str = "condition", raise_on_timeout: bool = True) -> Any:
    """Poll ``predicate`` until truthy (returned) or ``timeout`` s (AssertionError)."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() >= deadline:
            if raise_on_timeout:
                raise AssertionError(f"timed out after {timeout} s waiting for {what}")
            return value
        time.sleep(interval)


def write_match(path: Path, **values: Any) -> Path:
    path.write_text(yaml.safe_dump(values, sort_keys=False))
    return path


def children_of(run_dir: Path) -> dict[str, int]:
    try:
        return json.loads((run_dir / "children.json").read_text())["children"]
    except (OSError, ValueError, KeyError):
        return {}


def read_summary(run_dir: Path) -> dict[str, Any]:
    return json.loads((run_dir / "summary.json").read_text())


def learning_psp(cfg: Any) -> Callable[[Any], Any]:
    """A factory of the headless psp team with ``LEARNING``, for ``Match``: the team the
    launcher's player nodes run a copy of when given ``home: psp, learning: LEARNING``."""
    from psp_ros.config import config_dir, load_yaml
    from psp_ros.learning import load_learner_config
    from psp_ros.teams import build_team

    learner = load_learner_config({**load_yaml(config_dir() / "learning.yaml"), **LEARNING})
    return lambda rng: build_team("psp", cfg, rng, learning=learner)


def python_module(module: str, *args: str) -> list[str]:
    return [sys.executable, "-m", module, *args]


def hand_started_match(seed: int, cycles: int, summary_path: Path, unums: str = "1-11"
                       ) -> dict[str, list[str]]:
    """The command lines of a lockstep match started by hand, as a user may, without
    the launcher: the referee (a generous lockstep wait, its summary to
    ``summary_path``), the players ``unums`` in one process, opp_a."""
    return {
        "referee": python_module(
            "psp_ros.ros.referee_node", "--ros-args", "-p", f"seed:={seed}",
            "-p", f"max_cycles:={cycles}", "-p", "lockstep_timeout:=10.0",
            "-p", f"summary_path:={summary_path}"),
        "players": python_module("psp_ros.ros.players_node", "--unums", unums,
                                 "--ros-args", "-p", f"seed:={seed}"),
        "opponent": python_module("psp_ros.ros.opponent_node", "--ros-args",
                                  "-p", f"seed:={seed}", "-p", "team:=opp_a"),
    }


class WorldWatcher:
    """Records the cycle of every /psp/world_state message, in a background thread."""

    def __init__(self, domain_id: int) -> None:
        import rclpy
        from psp_ros_msgs.msg import WorldState
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rclpy.task import Future

        from psp_ros.ros.codec import world_state_from_serialized
        from psp_ros.ros.runtime import make_executor

        self.cycles: list[int] = []
        self._decode = world_state_from_serialized
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f"_psp_test_watcher_{os.getpid()}", context=self.context)
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.node.create_subscription(WorldState, "/psp/world_state", self._on_state, qos,
                                      raw=True)
        self.executor = make_executor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = Future()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on_state(self, data: bytes) -> None:
        self.cycles.append(self._decode(data).cycle)

    def _spin(self) -> None:
        from psp_ros.ros.runtime import spin_until

        with contextlib.suppress(Exception):
            spin_until(self.executor, self._stop, 600.0)

    def close(self) -> None:
        import rclpy

        self._stop.set_result(True)
        self._thread.join(timeout=5.0)
        with contextlib.suppress(Exception):
            self.executor.shutdown()
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
