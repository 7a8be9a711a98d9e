"""Only the match's own nodes drive the match (issue 29).

A node that is not part of the match publishes valid commands for left player 3 and
for the right team every cycle, and replays world states of another timeline: the
match must be the headless one bit for bit, and the stray named where a user looks
(the summary, the launcher's output, the referee's log and /diagnostics, the players'
logs).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes_harness import hand_started_match, read_summary, wait_for
from stray_peer import STRAY_NODE, STRAY_UNUM

from psp_ros.experiments.match import Match
from psp_ros.ros import topics
from psp_ros.ros.topics import qualified as Q
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

PEER = str(Path(__file__).with_name("stray_peer.py"))
CYCLES = 1500
SEED = 5
STRAY = f"{topics.NAMESPACE}/{STRAY_NODE}"


def headless(cycles: int = CYCLES) -> dict:
    cfg = load_sim_config()
    match = Match("non-planning", "opp_a", cfg, SEED)
    match.run(cycles)
    return compared(headless_summary(match))


def foreign_of(summary: dict) -> dict[str, dict[str, int]]:
    out: dict[str, dict[str, int]] = {}
    for entry in summary["foreign_publishers"]:
        out.setdefault(entry["topic"], {})[entry["node"]] = entry["samples"]
    return out


@pytest.mark.ros
def test_stray_commands_are_ignored_counted_and_named(launch: Callable, spawn: Callable
                                                      ) -> None:
    # The stray first (it publishes no world state: the launcher's guard lets the match
    # start); the referee holds cycle 0 until the match's nodes answer, so the stray
    # hears every cycle from the first.
    stray = spawn("stray", [sys.executable, PEER, "--commands"])
    launcher, run_dir = launch(home="non-planning", away="opp_a", seed=SEED,
                               max_cycles=CYCLES, lockstep_timeout=10.0,
                               players_per_process=11)

    assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    assert stray.wait(timeout=30) == 0, stray.output()
    summary = read_summary(run_dir)
    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    assert compared(summary) == headless()  # the match nobody but its nodes played

    # Counted, by topic and node, in the summary ...
    foreign = foreign_of(summary)
    player_topic = Q(topics.player_command(STRAY_UNUM))
    assert set(foreign) == {player_topic, Q(topics.RIGHT_COMMAND)}, foreign
    assert set(foreign[player_topic]) == {STRAY} == set(foreign[Q(topics.RIGHT_COMMAND)])
    sent = int(stray.output().split("stray sent ")[1].split()[0])
    assert sent > CYCLES // 2, stray.output()
    ignored = foreign[player_topic][STRAY] + foreign[Q(topics.RIGHT_COMMAND)][STRAY]
    assert ignored == summary["dropped"]["foreign"] and ignored >= sent  # every one of them
    # ... once on the launcher's output, and in its end-of-match summary ...
    out = launcher.output()
    for topic in (player_topic, Q(topics.RIGHT_COMMAND)):
        line = f"error: {STRAY} on {topic} is not a node of this match"
        assert out.count(line) == 1, out[-3000:]
    assert f"ignored, not of this match: {STRAY} on {player_topic} (" in out
    # ... and in the referee's log, named once as an error, then rate-limited counts.
    log = (run_dir / "referee.log").read_text()
    assert log.count(f"{STRAY} publishes on {player_topic} and is not this match's "
                     f"/psp/player_{STRAY_UNUM}") == 1
    assert "dropped (foreign)" in log and "Traceback" not in log


@pytest.mark.ros
def test_players_follow_only_their_referee(spawn: Callable, tmp_path: Path) -> None:
    # No launcher: its guard would (rightly) refuse to start beside another publisher
    # of the world state. The nodes started by hand, as a user may.
    summary_path = tmp_path / "summary.json"
    argv = hand_started_match(SEED, CYCLES, summary_path)
    referee = spawn("referee", argv["referee"])
    stray = spawn("stray", [sys.executable, PEER, "--replay", "--commands"])
    # The match's other nodes once the stray is in the match's first cycle.
    wait_for(lambda: "stray heard cycle 0" in stray.output(), 60, what="the stray's cycle 0")
    players = spawn("players", argv["players"])
    opponent = spawn("opponent", argv["opponent"])

    assert referee.wait(timeout=180) == 0, referee.output()[-3000:]
    assert stray.wait(timeout=30) == 0, stray.output()
    summary = json.loads(summary_path.read_text())
    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    assert compared(summary) == headless()
    replayed = int(stray.output().split(" command pairs and ")[1].split()[0])
    assert replayed > CYCLES // 2, stray.output()
    for node in (players, opponent):
        assert node.wait(timeout=30) == 0  # they end on the real referee's TIME_OVER
        log = node.output()
        assert log.count(f"{STRAY} publishes on {Q(topics.WORLD_STATE)} and is not this "
                         f"match's referee") == 1, log[-2000:]  # one subscription each
        assert "Traceback" not in log
