"""Two matches in one ROS domain under two namespaces: neither hears the other, each
plays its own headless match, and the inspector verbs see the one they are pointed at
(``--namespace``)."""

from __future__ import annotations

import signal
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes_harness import LEARNING, learning_psp, python_module, read_summary, wait_for

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

OTHER = "/m2"


def cli(env: dict[str, str], *args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run(python_module("psp_ros.cli.main", *args), env=env,
                          capture_output=True, text=True, timeout=timeout)


def kicked_off(run_dir: Path) -> bool:
    log = run_dir / "referee.log"
    return log.exists() and "kick-off" in log.read_text()


@pytest.mark.ros
def test_two_matches_share_a_domain_under_two_namespaces(
        launch: Callable, ros_env: dict[str, str]) -> None:
    # Started together: each launcher's another-match guard looks in its own namespace.
    # No cycle limit: both run while the verbs look, and are stopped by hand.
    first, first_dir = launch("first", seed=1, home="non-planning", away="opp_a",
                              max_cycles=0, players_per_process=11, lockstep_timeout=30.0)
    second, second_dir = launch("second", "--namespace", OTHER, seed=2, home="psp",
                                away="opp_b", max_cycles=0, players_per_process=11,
                                lockstep_timeout=30.0, learning=LEARNING)
    for run_dir in (first_dir, second_dir):
        wait_for(lambda d=run_dir: kicked_off(d), 120, what=f"kick-off in {run_dir.name}")

    topic_list = cli(ros_env, "topic", "list", "--namespace", OTHER)
    assert topic_list.returncode == 0, topic_list.stderr
    listed = topic_list.stdout.split()
    assert f"{OTHER}/world_state" in listed and f"{OTHER}/clock" in listed
    assert f"{OTHER}/left/player_7/command" in listed and f"{OTHER}/right/command" in listed
    assert all(name.startswith(f"{OTHER}/") for name in listed), listed

    everything = cli(ros_env, "topic", "list").stdout.split()
    # The default match keeps /clock; the other's clock is its own.
    assert {"/psp/world_state", "/clock", f"{OTHER}/world_state", f"{OTHER}/clock"} \
        <= set(everything)

    node_list = cli(ros_env, "node", "list", "--namespace", OTHER)
    assert node_list.returncode == 0, node_list.stderr
    nodes = set(node_list.stdout.split())
    assert {f"{OTHER}/referee", f"{OTHER}/launcher", f"{OTHER}/opponent",
            *(f"{OTHER}/player_{u}" for u in range(1, 12))} == nodes

    seed = cli(ros_env, "param", "get", "referee", "seed", "--namespace", OTHER)
    assert (seed.returncode, seed.stdout.strip()) == (0, "Integer value is: 2"), seed.stderr
    default_seed = cli(ros_env, "param", "get", "referee", "seed")
    assert default_seed.stdout.strip() == "Integer value is: 1", default_seed.stderr

    status = cli(ros_env, "team", "status", "--namespace", OTHER, "--timeout", "60")
    assert status.returncode == 0, status.stdout + status.stderr
    assert status.stdout.strip().splitlines()[-1].startswith("11/11 players agree at ")

    nowhere = cli(ros_env, "node", "info", "referee", "--namespace", "/m3", "--timeout", "5")
    assert nowhere.returncode == 1
    assert "no node /m3/referee on the graph" in nowhere.stderr
    assert f"No match runs under /m3; matches on the graph: {OTHER}, /psp (pick one with " \
           f"--namespace)" in nowhere.stderr, nowhere.stderr

    swap = cli(ros_env, "swap-opponent", "opp_b", "--namespace", "/m3", "--timeout", "5")
    assert swap.returncode == 1
    assert "no launcher found on /m3/launcher/swap" in swap.stderr, swap.stderr

    for proc in (first, second):
        assert proc.proc.poll() is None, proc.output()[-3000:]
        proc.proc.send_signal(signal.SIGINT)
    for proc in (first, second):
        assert proc.wait(timeout=60) == 128 + signal.SIGINT, proc.output()[-3000:]

    cfg = load_sim_config()
    for run_dir, home, away, seed_ in ((first_dir, "non-planning", "opp_a", 1),
                                       (second_dir, learning_psp(cfg), "opp_b", 2)):
        summary = read_summary(run_dir)
        assert summary["cycles"] > 0 and summary["misses"]["total"] == 0, summary["misses"]
        # Nothing of the other match reached this one's referee.
        assert {k: v for k, v in summary["dropped"].items() if v} == {}
        match = Match(home, away, cfg, seed_)
        match.run(summary["cycles"])
        assert compared(summary) == compared(headless_summary(match)), run_dir.name
    for proc in (first, second):
        out = proc.output()
        assert "another psp_ros match" not in out and "publishers of" not in out, out[-3000:]
        assert "Traceback" not in out
