"""Fixtures for tests that start real rclpy processes.

Every test that asks for ``ros_env`` gets a ROS_DOMAIN_ID of its own and
localhost-only discovery, so parallel runs (several pytest sessions, CI jobs on
one machine) never see each other's participants. Child processes started with
``spawn_python`` inherit that environment and are always killed at teardown.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from ros_harness import Child, stop


@pytest.fixture
def spawn_python(ros_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., Child]]:
    """``spawn(name, *args)`` runs ``python *args`` in this test's ROS environment.

    Children lead their own process group (so a kill reaches all of it) and
    are stopped at teardown whether the test passed or not.
    """
    children: list[Child] = []

    def spawn(name: str, *args: str) -> Child:
        log_path = tmp_path / f"{name}.log"
        with log_path.open("wb") as log:
            proc = subprocess.Popen(
                [sys.executable, *args], env=ros_env, stdin=subprocess.DEVNULL,
                stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
            )
        child = Child(name, proc, log_path)
        children.append(child)
        return child

    yield spawn
    for child in reversed(children):
        stop(child.proc)
