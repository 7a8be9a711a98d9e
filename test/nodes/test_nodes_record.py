"""``psp-ros launch --record``: the match's topics in a bag, from cycle 0, as played.

The bag's world states are the headless match's states of the same seed, cycle for
cycle, and a player's recorded commands are the headless team's commands for him: what
was recorded is what was played, with nothing missing.
"""

from __future__ import annotations

import os
import re
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from nodes_harness import alive, children_of, python_module, wait_for
from rosbags.rosbag2 import Reader

from psp_ros.experiments.match import Match
from psp_ros.ros import topics
from psp_ros.ros.recorder import typestore_for
from psp_ros.ros.topics import qualified as Q
from psp_ros.sim.config import load_sim_config

CYCLES = 600
SEED = 2
UNUM = 9


class Recording:
    """A team that notes player UNUM's command of every cycle it acts in."""

    def __init__(self, team: Any) -> None:
        self.team, self.name = team, team.name
        self.commands: dict[int, tuple[int, float, float]] = {}

    def act(self, state: Any) -> Any:
        cmd = self.team.act(state)
        i = UNUM - 1
        self.commands[state.cycle] = (int(cmd.kind[i]), float(cmd.power[i]),
                                      float(cmd.direction[i]))
        return cmd


def headless() -> tuple[dict[int, Any], dict[int, tuple[int, float, float]]]:
    """The state of each cycle and player UNUM's command in it, headless."""
    match = Match("non-planning", "opp_a", load_sim_config(), SEED)
    match.home = home = Recording(match.home)
    states = {0: match.state}
    for _ in range(CYCLES):
        state = match.step()
        states[state.cycle] = state.copy()
    return states, home.commands


@pytest.mark.ros
def test_a_recorded_match_is_the_match_played(launch: Callable, spawn: Callable,
                                              tmp_path: Path) -> None:
    # A second recorder, by hand, of every topic: -a finds them on the graph.
    every = tmp_path / "every"
    by_hand = spawn("by_hand", python_module("psp_ros.cli.main", "bag", "record", "-a",
                                             "-o", str(every)))
    launcher, run_dir = launch(max_cycles=CYCLES, seed=SEED, players_per_process=11,
                               record=True)
    assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    by_hand.proc.send_signal(signal.SIGINT)
    assert by_hand.proc.wait(timeout=60) == 0, by_hand.log_path.read_text()[-2000:]
    out = launcher.output()
    bag = run_dir / "bag"
    # From cycle 0 (the referee waited for the recorder). Under a heavy load a recorder
    # can still fall behind and lose cycles; then it must say how many, as below.
    said = re.search(r"world states of cycles 0\.\.(\d+)(, none missing|: (\d+) cycles "
                     r"missing)", out)
    assert said and int(said.group(1)) == CYCLES, out[-3000:]
    lost = int(said.group(3) or 0)
    assert f"(psp-ros bag info {bag})" in out
    assert not alive(children_of(run_dir)["recorder"])  # stopped with the match

    states, commands = headless()

    kinds = ["psp_ros_msgs/msg/WorldState", "psp_ros_msgs/msg/PlayerCommand"]
    store = typestore_for(kinds)
    seen: set[int] = set()
    recorded_commands = {}
    commands_read = 0
    command_cycles: dict[str, set[int]] = {}
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections
                  if c.topic == Q(topics.WORLD_STATE) or c.topic.endswith("/command")]
        for conn, _, raw in reader.messages(connections=wanted):
            msg = store.deserialize_cdr(raw, conn.msgtype)
            if conn.topic == Q(topics.WORLD_STATE):
                s = states[msg.cycle]
                assert (msg.ball.x, msg.ball.y) == tuple(s.ball_pos.tolist()), msg.cycle
                assert np.array_equal([(p.x, p.y) for p in msg.players], s.pos), msg.cycle
                assert (msg.score_left, msg.score_right) == s.score
                seen.add(msg.cycle)
                continue
            command_cycles.setdefault(conn.topic, set()).add(msg.cycle)
            if conn.topic == Q(topics.player_command(UNUM)):
                recorded_commands[msg.cycle] = (msg.kind, msg.power, msg.direction)
                commands_read += 1
    assert len(seen) == CYCLES + 1 - lost and min(seen) == 0 and lost < CYCLES // 10
    assert {c: commands[c] for c in recorded_commands} == recorded_commands
    assert 0 in recorded_commands
    # The account of the commands is the bag's: every topic from its first cycle to the
    # last world state's but one. (Beside a full test run a recorder was once cut off
    # from the players' process after cycle 43, its other topics complete: the account
    # must say so, and does.)
    assert len(command_cycles) == 12 and {min(c) for c in command_cycles.values()} == {0}
    missing = sum(CYCLES - len(c) for c in command_cycles.values())
    told = "none missing" if not missing else f"{missing} missing on " \
        f"{sum(1 for c in command_cycles.values() if len(c) < CYCLES)} topics"
    assert f"commands on 12 topics, from cycle 0, {told}" in out or \
        f"commands on 12 topics, from cycle 0: {told}" in out, (told, out[-2500:])

    # -a: what every node logs (found by discovery), and what it has of the world state
    # is the match's. How much of it depends on when discovery matched this recorder,
    # which nothing waits for: in a loaded CI run, 500 cycles into the match.
    with Reader(every) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        wanted = [c for c in reader.connections if c.topic == Q(topics.WORLD_STATE)]
        for conn, _, raw in reader.messages(connections=wanted):
            msg = store.deserialize_cdr(raw, conn.msgtype)
            assert (msg.ball.x, msg.ball.y) == tuple(states[msg.cycle].ball_pos.tolist())
    assert counts.get("/rosout", 0) > 0, counts

    info = spawn("info", python_module("psp_ros.cli.main", "bag", "info", str(bag)))
    assert info.proc.wait(timeout=60) == 0
    text = info.log_path.read_text()
    assert "Storage id: mcap" in text
    # Every message, cycle 0 more than once: the referee republishes it until kick-off,
    # and every node answers each time (all of it was on the wire).
    line = f"  {Q(topics.player_command(UNUM))} [psp_ros_msgs/msg/PlayerCommand]: "
    assert int(text.split(line)[1].split()[0]) == commands_read, text


@pytest.mark.ros
def test_a_recorder_that_ends_before_the_kick_off_stops_the_launch(
        launch: Callable, tmp_path: Path) -> None:
    # The referee would wait startup_timeout (here far longer than the launch is given)
    # for a recorder that is gone, then play a match that is not recorded.
    launcher, run_dir = launch(max_cycles=CYCLES, players_per_process=11, record=True,
                               startup_timeout=600.0)
    recorder = wait_for(lambda: children_of(run_dir).get("recorder"), timeout=30,
                        interval=0.02, what="the recorder's start")
    os.kill(recorder, signal.SIGKILL)  # long before it can report: rclpy takes a second
    assert launcher.wait(timeout=90) == 1, launcher.output()[-3000:]
    out = launcher.output()
    assert "error: the recorder ended before the kick-off (exit code -9)" in out, out
    assert "--no-record" in out
    assert not any(alive(pid) for pid in children_of(run_dir).values())
