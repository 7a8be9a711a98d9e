"""The first thing a node program does: make a stop during its start-up quiet.

A node process spends its first second importing rclpy, numpy and the team code,
before ``run_nodes`` installs its own SIGINT/SIGTERM handling (``stop_on_signals``).
Python's default turns a Ctrl-C there (or the launcher stopping a match that has just
started) into a KeyboardInterrupt traceback from whatever import was running. Until
the node's own handling takes over, a stop signal ends the process at once, with the
shell's status for it (128 + the signal) and nothing printed: there is nothing to
save yet. This module imports nothing heavy, so it can run before the rest.

The console scripts (``psp-ros-player`` ...) start here; ``python -m
psp_ros.ros.player_node`` (what the launcher runs) calls ``quiet_early_stops`` before
its own imports.
"""

from __future__ import annotations

import importlib
import os
import signal
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _exit_now(signum: int, frame: FrameType | None) -> None:
    os._exit(128 + signum)


def quiet_early_stops() -> None:
    """Until replaced, SIGINT and SIGTERM end the process at once, silently.

    A signal the parent set to be ignored stays ignored (as ``nohup`` asks)."""
    for sig in STOP_SIGNALS:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _exit_now)


def _run(module: str) -> int:
    quiet_early_stops()
    return importlib.import_module(f"psp_ros.ros.{module}").main()


def referee() -> int:
    """``psp-ros-referee``."""
    return _run("referee_node")


def player() -> int:
    """``psp-ros-player``."""
    return _run("player_node")


def players() -> int:
    """``psp-ros-players``."""
    return _run("players_node")


def opponent() -> int:
    """``psp-ros-opponent``."""
    return _run("opponent_node")
