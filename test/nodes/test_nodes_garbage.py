"""Garbage on the command topics is rejected or clamped and counted; the match goes on
and its result for the honest players is what it would be without the extra messages."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from garbage_peer import garbage_row
from nodes_harness import hand_started_match

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_home_team
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.state import Commands, WorldState
from psp_ros.sim.summary import compared, headless_summary
from psp_ros.teams import Team

PEER = str(Path(__file__).with_name("garbage_peer.py"))
CYCLES = 600
SEED = 4
GARBAGE_UNUM = 11


class GarbageLast(Team):
    """The home team with player 11 sending exactly what the garbage peer sends."""

    name = "garbage-last"

    def __init__(self, config: SimConfig, seed: int) -> None:
        super().__init__(config, np.random.default_rng(0))
        self.inner = make_home_team("non-planning", config, seed)

    def act(self, obs: WorldState) -> Commands:
        cmd = self.inner.act(obs).copy()
        kind, power, direction = garbage_row(obs.cycle)
        cmd.kind[GARBAGE_UNUM - 1] = kind
        cmd.power[GARBAGE_UNUM - 1] = power
        cmd.direction[GARBAGE_UNUM - 1] = direction
        return cmd


@pytest.mark.ros
def test_garbage_is_counted_and_changes_nothing_else(spawn: Callable, tmp_path: Path) -> None:
    summary_path = tmp_path / "summary.json"
    argv = hand_started_match(SEED, CYCLES, summary_path, unums="1-10")
    referee = spawn("referee", argv["referee"])
    spawned = {
        "players": spawn("players", argv["players"]),
        "opponent": spawn("opponent", argv["opponent"]),
    }
    peer = spawn("garbage", [sys.executable, PEER, str(GARBAGE_UNUM)])

    assert referee.wait(timeout=120) == 0, referee.output()[-3000:]
    peer.wait(timeout=30)
    summary = json.loads(summary_path.read_text())

    cfg = load_sim_config()
    match = Match(GarbageLast(cfg, SEED), "opp_a", cfg, SEED)
    match.run(CYCLES)
    expected = compared(headless_summary(match))

    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    # Values: NaN, inf and unknown kinds rejected, out-of-range power clamped, by the
    # Referee's own sanitise, counted exactly as in the headless match.
    stats = summary["command_stats"]
    assert stats["rejected"] >= CYCLES * 3 // 4 - 1
    assert stats["clamped"] >= CYCLES // 4 - 1
    assert compared(summary) == expected
    # Wrong cycle, unknown unum, the other team's side, undecodable bytes, all from the
    # bound player 11: dropped before use, counted.
    dropped = summary["dropped"]
    answered = CYCLES  # the peer answers cycles 0 .. CYCLES-1
    assert answered - 2 <= dropped["future_cycle"] <= answered
    assert answered - 2 <= dropped["unknown_unum"] <= answered
    assert answered - 2 <= dropped["wrong_side"] <= answered
    assert answered - 2 <= dropped["malformed"] <= answered
    assert dropped["foreign"] == 0 and summary["foreign_publishers"] == []
    assert f"answered {answered} cycles" in peer.output()
    # ... and said in the referee's log, with every kind counted so far (at most every
    # 5 s: a flood of garbage does not flood the log).
    log = referee.output()
    said = [line for line in log.splitlines() if "dropped so far: " in line]
    assert said and len(said) < CYCLES // 10, len(said)
    last = said[-1].split("dropped so far: ")[1]
    assert {"future_cycle", "unknown_unum", "wrong_side"} <= set(last.split()[::2]), last
    assert " rejected, " in log and " clamped" in log and "so far " in log
    assert "Traceback" not in log
    # The world states no referee sends: ignored by every player and the opponent (the
    # peer is not the match's referee), and said so once in their logs, while the match
    # above stayed the headless one.
    sent = int(peer.output().split("sent ")[1].split()[0])
    assert sent >= 2, peer.output()
    for name in ("players", "opponent"):
        assert spawned[name].wait(timeout=30) == 0  # they end on TIME_OVER
        log = spawned[name].output()
        assert log.count(f"/psp/player_{GARBAGE_UNUM} publishes on /psp/world_state and "
                         f"is not this match's referee") == 1, name
        assert "bad world state" not in log and "Traceback" not in log, name
