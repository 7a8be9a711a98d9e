"""Fixtures for the distributed-match tests: a private ROS domain, children always killed.

``ros_env`` gives each test a ROS_DOMAIN_ID of its own (machine-wide lock) and
localhost discovery. ``spawn`` starts a child process in its own session with that
environment; ``launch`` starts ``psp-ros launch`` on a match YAML. At teardown every
child, and every node a launcher recorded in its run folder, is killed by process
group whether the test passed or not.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from nodes_harness import (
    Proc,
    alive,
    children_of,
    python_module,
    stop_group,
    write_match,
)


@pytest.fixture
def spawn(ros_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., Proc]]:
    """``spawn(name, argv)``: run argv in this test's ROS environment, own session."""
    procs: list[Proc] = []
    run_dirs: list[Path] = []

    def start(name: str, argv: list[str], run_dir: Path | list[Path] | None = None) -> Proc:
        """``run_dir``: where the program's launcher writes children.json (one folder,
        or one per match it runs), so that teardown also stops any node it left."""
        log_path = tmp_path / f"{name}.log"
        with log_path.open("wb") as log:
            proc = subprocess.Popen(argv, env=ros_env, stdin=subprocess.DEVNULL, stdout=log,
                                    stderr=subprocess.STDOUT, start_new_session=True)
        p = Proc(name, proc, log_path)
        procs.append(p)
        if isinstance(run_dir, Path):
            run_dirs.append(run_dir)
        elif run_dir is not None:
            run_dirs.extend(run_dir)
        return p

    yield start
    for p in reversed(procs):
        stop_group(p.pid, p.proc)
    for run_dir in run_dirs:
        for pid in children_of(run_dir).values():
            if alive(pid):
                stop_group(pid)


@pytest.fixture
def launch(spawn: Callable[..., Proc], tmp_path: Path) -> Callable[..., tuple[Proc, Path]]:
    """``launch(name, **match_yaml)``: start ``psp-ros launch``; (process, run folder)."""

    def start(name: str = "launcher", *extra: str, **match: Any) -> tuple[Proc, Path]:
        cfg = write_match(tmp_path / f"{name}.yaml", **match)
        run_dir = tmp_path / f"{name}_run"
        argv = python_module("psp_ros.cli.main", "launch", str(cfg), "--run-dir",
                             str(run_dir), "--quiet", *extra)
        return spawn(name, argv, run_dir=run_dir), run_dir

    return start
