"""``psp-ros topic`` and ``psp-ros node`` against a live match."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from nodes_harness import python_module, wait_for
from rosbags.rosbag2 import Reader


def cli(env: dict[str, str], *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(python_module("psp_ros.cli.main", *args), env=env,
                          capture_output=True, text=True, timeout=timeout)


def until_complete(env: dict[str, str], args: tuple[str, ...], needles: list[str],
                   timeout: float = 30.0) -> str:
    """Run ``psp-ros ARGS`` until its output holds every needle (bounded); the output.

    A topic not discovered yet is "unknown topic" (exit 1) the first times round: that
    is retried too, any other failure is not."""
    deadline = time.monotonic() + timeout
    while True:
        result = cli(env, *args)
        undiscovered = result.returncode == 1 and "unknown topic" in result.stderr
        assert result.returncode == 0 or undiscovered, result.stderr
        missing = [n for n in needles if n not in result.stdout]
        if not missing and not undiscovered:
            return result.stdout
        assert time.monotonic() < deadline, \
            f"psp-ros {' '.join(args)} never showed {missing}:\n{result.stdout}{result.stderr}"


@pytest.mark.ros
def test_inspector_sees_the_live_match(launch: Callable, ros_env: dict[str, str],
                                       tmp_path: Path) -> None:
    _, run_dir = launch(max_cycles=0, players_per_process=11)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")

    echo = cli(ros_env, "topic", "echo", "/psp/world_state", "--once", "--timeout", "30")
    assert echo.returncode == 0, echo.stderr
    text = echo.stdout
    assert text.endswith("---\n")
    msg = yaml.safe_load(text[: -len("---\n")])
    assert msg["cycle"] > 0
    assert list(msg)[:3] == ["header", "cycle", "play_mode"]  # declaration order
    assert set(msg["ball"]) == {"x", "y", "vx", "vy"}
    assert len(msg["players"]) == 22
    assert msg["players"][11] | {"x": 0, "y": 0, "vx": 0, "vy": 0, "heading": 0} == {
        "side": 1, "unum": 1, "x": 0, "y": 0, "vx": 0, "vy": 0, "heading": 0}

    two = cli(ros_env, "topic", "echo", "/clock", "-n", "2", "--timeout", "30")
    assert two.returncode == 0, two.stderr
    assert two.stdout.count("---\n") == 2 and "clock:" in two.stdout

    # `topic echo ... | head`: the reader going away ends the command quietly.
    for verb in (("echo", "/psp/world_state"), ("hz", "/psp/world_state")):
        piped = subprocess.run(
            " ".join([*python_module("psp_ros.cli.main", "topic", *verb, "--timeout", "30"),
                      "| head -n 3"]), shell=True, env=ros_env, capture_output=True,
            text=True, timeout=90)
        assert piped.stdout.count("\n") == 3, piped
        # No FATAL, no stack (a "waiting for ... to appear" notice may come first, when
        # this call's discovery has not heard the referee yet).
        for word in ("FATAL", "Traceback", "BrokenPipe", "Exception"):
            assert word not in piped.stderr, piped.stderr

    # /diagnostics is stamped with the simulated time of the cycle it reports, as the
    # world state and /clock are: one time line in a bag.
    diag = cli(ros_env, "topic", "echo", "/diagnostics", "--once", "--timeout", "30")
    assert diag.returncode == 0, diag.stderr
    report = yaml.safe_load(diag.stdout[: -len("---\n")])
    values = {kv["key"]: kv["value"] for kv in report["status"][0]["values"]}
    stamp = report["header"]["stamp"]
    assert stamp["sec"] * 10 + stamp["nanosec"] // 100_000_000 == int(values["cycle"])
    assert values["world_state_publishers"] == "1"

    # Discovery starts from scratch in every call (no daemon) and, on a loaded
    # machine, may not have heard every participant yet: ask again, bounded.
    until_complete(ros_env, ("topic", "list", "-t"), [
        "/psp/world_state [psp_ros_msgs/msg/WorldState]",
        "/psp/right/command [psp_ros_msgs/msg/TeamCommand]"])
    until_complete(ros_env, ("topic", "info", "/psp/left/player_7/command", "-v"), [
        "Type: psp_ros_msgs/msg/PlayerCommand", "Publisher count: 1", "/psp/player_7"])
    until_complete(ros_env, ("node", "list"), [
        *(f"/psp/{n}\n" for n in ("referee", "opponent", "launcher")),
        *(f"/psp/player_{u}\n" for u in range(1, 12))])

    hz = cli(ros_env, "topic", "hz", "/psp/world_state", "--duration", "2.5",
             "--timeout", "20")
    assert hz.returncode == 0, hz.stderr
    assert "average rate:" in hz.stdout
    rate = float(hz.stdout.split("average rate:")[1].split()[0])
    assert rate > 5.0, hz.stdout  # lockstep runs far faster than real time

    # The match as markers, for RViz or Foxglove: the whole picture in each message,
    # about ten a second (the referee's markers_period), however fast the match runs.
    drawn = cli(ros_env, "topic", "echo", "/psp/markers", "--once", "--timeout", "30")
    assert drawn.returncode == 0, drawn.stderr
    markers = yaml.safe_load(drawn.stdout[: -len("---\n")])["markers"]
    assert {m["ns"] for m in markers} == {"grass", "lines", "players", "headings", "ball",
                                          "numbers", "score"}
    players = next(m for m in markers if m["ns"] == "players")
    assert len(players["points"]) == 22 and players["header"]["frame_id"] == "pitch"
    score = next(m for m in markers if m["ns"] == "score")["text"]
    cycle = int(score.split("cycle ")[1].split()[0])
    stamp = players["header"]["stamp"]
    assert stamp["sec"] * 10 + stamp["nanosec"] // 100_000_000 == cycle > 0
    hz = cli(ros_env, "topic", "hz", "/psp/markers", "--duration", "2.5", "--timeout", "20")
    assert hz.returncode == 0, hz.stderr
    drawn_rate = float(hz.stdout.split("average rate:")[1].split()[0])
    assert 2.0 < drawn_rate < 20.0 < rate, (hz.stdout, rate)

    # A recording by hand beside the running match: --duration S holds S seconds of it
    # (every message is stamped with its time of receipt, within the recording's span,
    # give or take the last callback; a drain after the stop used to add 3 s of a match
    # that never goes quiet).
    bag = tmp_path / "two_seconds"
    made = cli(ros_env, "bag", "record", "/psp/world_state", "--duration", "2", "-o",
               str(bag), timeout=90)
    assert made.returncode == 0, made.stderr
    with Reader(bag) as reader:
        assert reader.message_count > 0, made.stdout
        assert reader.duration <= 2_300_000_000, reader.duration
    assert "for 2 s from the first message" in made.stdout
    # --duration counts from the first message (discovery can take longer than 2 s
    # here); a topic that stays silent ends the recording after --wait, and says so.
    quiet = tmp_path / "silent"
    made = cli(ros_env, "bag", "record", "/psp/launcher/swap_result", "--duration", "1",
               "--wait", "2", "-o", str(quiet), timeout=90)
    assert made.returncode == 1, made.stderr  # nothing found: an empty bag
    assert "error: no message was recorded (the bag is empty)" in made.stderr, made.stderr
    with Reader(quiet) as reader:
        assert reader.message_count == 0

    # On the graph (the launcher's publisher) but silent: a clear exit 1, not a hang.
    silent = cli(ros_env, "topic", "hz", "/psp/launcher/swap_result", "--duration", "1",
                 "--timeout", "3")
    assert silent.returncode == 1 and "no message on /psp/launcher/swap_result" in silent.stderr

    missing = cli(ros_env, "topic", "echo", "/psp/no_such_topic", "--timeout", "1")
    assert missing.returncode == 1 and "not found" in missing.stderr
    # A longer wait is announced at once, so a misspelt name is not a silent hang.
    missing = cli(ros_env, "topic", "echo", "/psp/no_such_topic", "--timeout", "2.5")
    assert missing.returncode == 1 and missing.stderr.splitlines()[0] == (
        "psp-ros topic echo: waiting for up to 2.5 s for /psp/no_such_topic to appear on "
        "the graph (psp-ros topic list shows what is there; Ctrl-C to stop)")
