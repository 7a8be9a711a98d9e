"""``psp-ros topic echo TOPIC TYPE``: a type the graph contradicts is refused at once."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from psp_ros.cli.main import main
from psp_ros.ros.introspect import full_type_name

PEER = str(Path(__file__).with_name("ros_peer.py"))
TOPIC = "/psp_test/world_state"


@pytest.mark.parametrize(("given", "full"), [
    ("std_msgs/msg/String", "std_msgs/msg/String"), ("std_msgs/String", "std_msgs/msg/String"),
    (" psp_ros_msgs/msg/WorldState ", "psp_ros_msgs/msg/WorldState")])
def test_full_type_name(given: str, full: str) -> None:
    assert full_type_name(given) == full


def test_a_type_that_is_not_installed_is_refused_before_the_graph(capsys) -> None:
    assert main(["topic", "echo", TOPIC, "nope_msgs/msg/Nope", "--timeout", "30"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "psp-ros topic echo: error: message type 'nope_msgs/msg/Nope' " \
                          "is not installed"


def cli(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    # A process of its own: rclpy's EventsExecutor enables faulthandler on sys.stderr,
    # which pytest's capture replaces with a file that has no descriptor.
    return subprocess.run([sys.executable, "-m", "psp_ros.cli.main", *args], env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.mark.ros
def test_echo_with_the_wrong_type_says_the_graphs_type(
        ros_env: dict[str, str], spawn_python: Callable) -> None:
    spawn_python("publisher", PEER, "publish", "WorldState", TOPIC, "--linger", "60")
    # Refused as soon as discovery shows the publisher, long before the --timeout.
    start = time.monotonic()
    wrong = cli(ros_env, "topic", "echo", TOPIC, "std_msgs/msg/String", "--once",
                "--timeout", "40", "--spin-time", "0")
    assert wrong.returncode == 2, wrong.stderr
    assert wrong.stderr.strip().splitlines()[-1] == (
        f"psp-ros topic echo: error: {TOPIC} has type psp_ros_msgs/msg/WorldState, not "
        f"std_msgs/msg/String (leave the type out to use the graph's)")
    assert "no message" not in wrong.stderr and "Traceback" not in wrong.stderr
    assert time.monotonic() - start < 30
    # The right type, also in its short form, prints the (transient local) message.
    right = cli(ros_env, "topic", "echo", TOPIC, "psp_ros_msgs/WorldState", "--once",
                "--timeout", "40")
    assert right.returncode == 0, right.stderr
    assert yaml.safe_load(right.stdout.removesuffix("---\n"))["cycle"] == 1234


if __name__ == "__main__":
    sys.exit(pytest.main([__file__]))
