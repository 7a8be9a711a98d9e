"""An opponent of one's own: ``away: external`` and examples/opponent_node.py.

The launcher starts no opponent; the example node, which imports only rclpy and
psp_ros_msgs, plays the right team. Its policy has no randomness, so the match it
plays must be, bit for bit, the headless match in which the same function answers the
same world-state messages: that holds the whole topic contract it relies on (frame,
units, cycles, repeats) to what the referee does.
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from nodes_harness import python_module, read_summary, wait_for

from psp_ros.experiments.match import Match
from psp_ros.ros.codec import world_state_to_msg
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import N_PER_TEAM, WorldState
from psp_ros.sim.summary import compared, headless_summary

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "opponent_node.py"
CYCLES = 800
SEED = 4


def example_module():
    spec = importlib.util.spec_from_file_location("example_opponent", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class ExampleMatch(Match):
    """The headless match with the example's ``team_commands`` as the right team."""

    def __init__(self, seed: int) -> None:
        super().__init__("non-planning", "idle", load_sim_config(), seed)
        self.example = example_module()

    def step(self) -> WorldState:
        left = self.home.act(self.state)
        right = self.example.team_commands(world_state_to_msg(self.state))
        cmd = self._cmd
        cmd.kind[:N_PER_TEAM], cmd.power[:N_PER_TEAM] = left.kind, left.power
        cmd.direction[:N_PER_TEAM] = left.direction
        rows = np.array(right, dtype=np.float64)
        cmd.kind[N_PER_TEAM:] = rows[:, 0].astype(cmd.kind.dtype)
        cmd.power[N_PER_TEAM:], cmd.direction[N_PER_TEAM:] = rows[:, 1], rows[:, 2]
        self.state = self.referee.step(cmd)
        return self.state


@pytest.mark.ros
def test_the_example_opponent_plays_a_launched_match_bit_for_bit(launch: Callable,
                                                                  spawn: Callable) -> None:
    launcher, run_dir = launch("launcher", "--json", home="non-planning", away="external",
                               seed=SEED, max_cycles=CYCLES, players_per_process=11)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "lockstep match" in referee_log.read_text(), 90,
             what="the referee's start")
    example = spawn("example", [sys.executable, str(EXAMPLE)])
    assert launcher.wait(timeout=300) == 0, launcher.output()[-3000:]
    assert example.wait(timeout=30) == 0, example.output()[-2000:]
    assert f"time over at cycle {CYCLES}" in example.output()
    assert not (run_dir / "opponent.log").exists()  # the launcher started no opponent
    summary = read_summary(run_dir)
    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    match = ExampleMatch(SEED)
    owners: set[int] = set()
    match.run(CYCLES, on_cycle=lambda state: owners.add(int(state.ball_owner)))
    assert compared(summary) == compared(headless_summary(match))
    # It plays: its players reach the ball and kick it (a team standing still would not).
    assert any(owner >= N_PER_TEAM for owner in owners), owners


def test_the_example_kicks_at_the_left_goal_and_holds_its_places():
    example = example_module()
    state = Match("idle", "idle", load_sim_config(), 1).state
    msg = world_state_to_msg(state)
    commands = example.team_commands(msg)
    assert len(commands) == 11
    for kind, power, direction in commands:
        assert kind in (0, 1, 2, 3) and -100.0 <= power <= 100.0
        assert np.isfinite(direction) and -np.pi <= direction <= np.pi
    # The ball at the feet of our number 10: it kicks toward x = -52.5.
    p = msg.players[N_PER_TEAM + 9]
    msg.ball.x, msg.ball.y = p.x - 0.5, p.y
    kind, power, direction = example.team_commands(msg)[9]
    assert (kind, power) == (3, 100.0)
    assert abs(example.wrap(p.heading + direction) - np.arctan2(-p.y, -52.5 - p.x)) < 1e-9


@pytest.mark.ros
def test_swap_to_an_external_opponent_and_back(launch: Callable, spawn: Callable,
                                               ros_env: dict[str, str]) -> None:
    import subprocess

    def swap(team: str) -> str:
        done = subprocess.run(python_module("psp_ros.cli.main", "swap-opponent", team,
                                            "--timeout", "30"),
                              env=ros_env, capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        return done.stdout.strip()

    launcher, run_dir = launch("launcher", home="non-planning", away="opp_a", seed=SEED,
                               max_cycles=6000, players_per_process=11)
    referee_log = run_dir / "referee.log"

    def referee_says(text: str, times: int = 1) -> bool:
        return referee_log.exists() and referee_log.read_text().count(text) >= times

    wait_for(lambda: referee_says("kick-off"), 90, what="kick-off")
    assert swap("external") == "ok external"
    example = spawn("example", [sys.executable, str(EXAMPLE)])
    wait_for(lambda: referee_says("/psp/right/command: now from /psp/my_opponent"), 60,
             what="the referee taking the example's commands")
    assert swap("opp_b") == "ok opp_b"
    # Told by the launcher, the referee lets the example go and binds the new opp_b,
    # while the example (still running) is ignored as foreign.
    wait_for(lambda: referee_says("/psp/right/command: now from /psp/opponent", 2), 60,
             what="the referee taking opp_b's commands")
    assert launcher.wait(timeout=400) == 0, launcher.output()[-3000:]
    out = launcher.output()
    assert "opponent swapped" in out and ": external (the referee takes" in out
    assert "/psp/my_opponent on /psp/right/command is not a node of this match" in out
    summary = read_summary(run_dir)
    assert summary["time_over"] is True
    assert [f["node"] for f in summary["foreign_publishers"]] == ["/psp/my_opponent"]
    assert "opponent opp_b plays from cycle" in (run_dir / "opponent_2.log").read_text()
    assert example.wait(timeout=30) == 0
