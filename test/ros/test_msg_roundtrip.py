"""Messages cross a real ROS graph between two processes with every field intact."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest
from ros_harness import Child
from ros_peer import SAMPLES, to_jsonable

PEER = str(Path(__file__).with_name("ros_peer.py"))
ECHO_TIMEOUT_S = 20.0


@pytest.mark.ros
@pytest.mark.parametrize("type_name", sorted(SAMPLES))
def test_message_crosses_processes_exactly(
    type_name: str, spawn_python: Callable[..., Child], tmp_path: Path
) -> None:
    topic = f"/psp_test/{type_name.lower()}"
    out = tmp_path / "received.json"
    publisher = spawn_python("publisher", PEER, "publish", type_name, topic,
                             "--linger", str(ECHO_TIMEOUT_S + 10))
    echo = spawn_python("echo", PEER, "echo", type_name, topic, str(out),
                        "--timeout", str(ECHO_TIMEOUT_S))

    rc = echo.wait(timeout=ECHO_TIMEOUT_S + 10)

    assert rc == 0, f"echo failed:\n{echo.output()}\npublisher:\n{publisher.output()}"
    assert publisher.proc.poll() is None, f"publisher died:\n{publisher.output()}"
    received = json.loads(out.read_text())
    expected = to_jsonable(SAMPLES[type_name]())
    assert received == expected
