"""Small deterministic rule scenarios declared in YAML (config/scenarios/*.yaml).

A scenario puts the world in a situation (play mode, ball, some players, who last
touched the ball), feeds scripted commands, runs a number of cycles and records
what the referee did. The expectations are data too, so adding a rule test is
adding a file. See config/scenarios/README.md for the format.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from psp_ros.config import ConfigError, from_mapping, key_path, load_yaml
from psp_ros.sim.config import SimConfig
from psp_ros.sim.referee import Referee, derive_streams
from psp_ros.sim.state import (
    N_PER_TEAM,
    N_PLAYERS,
    CommandKind,
    Commands,
    PlayMode,
    Side,
    WorldState,
    player_index,
)


@dataclass(frozen=True, slots=True)
class ScriptedCommand:
    cycle: int
    index: int
    kind: CommandKind
    power: float
    direction: float


@dataclass(frozen=True, slots=True)
class Scenario:
    name: str
    description: str
    config: SimConfig
    play_mode: PlayMode
    pos: np.ndarray
    heading: np.ndarray
    ball_pos: np.ndarray
    ball_vel: np.ndarray
    ball_owner: int
    commands: tuple[ScriptedCommand, ...]
    cycles: int
    expect: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class ScenarioRun:
    """What happened: the states after every cycle and the play modes in order."""

    states: list[WorldState]
    modes: list[PlayMode]
    reward_total: float


#: What ``check_expectations`` compares (config/scenarios/README.md).
EXPECT_KEYS = frozenset({"modes", "final_mode", "score", "reward_total", "ball_pos",
                         "ball_tolerance", "ball_vel_x_sign", "min_distance", "own_halves"})


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _index(entry: dict[str, Any], where: str) -> int:
    try:
        return player_index(Side.parse(str(entry["side"])), int(entry["unum"]))
    except KeyError as exc:
        raise ConfigError(f"{where}: missing {exc.args[0]!r}") from None
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _vec(value: Any, where: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (2,) or not np.isfinite(arr).all():
        raise ConfigError(f"{where}: expected [x, y], found {value!r}")
    return arr


def load_scenario(path: str | Path, base_sim: dict[str, Any] | None = None) -> Scenario:
    """Read one scenario file; errors name the file and the key."""
    path = Path(path)
    data = load_yaml(path)
    where = str(path)
    known = {"name", "description", "sim", "play_mode", "ball", "players", "ball_owner",
             "commands", "cycles", "expect"}
    unknown = set(data) - known
    if unknown:
        raise ConfigError(f"{where}: unknown keys {sorted(unknown)}; valid: {sorted(known)}")
    expect = data.get("expect") or {}
    if not isinstance(expect, dict):
        raise ConfigError(f"{key_path(where, 'expect')}: expected a mapping of expectations, "
                          f"found {expect!r}")
    wrong = set(expect) - EXPECT_KEYS
    if wrong:  # a misspelt expectation would never be checked: the test could not fail
        raise ConfigError(f"{key_path(where, 'expect')}: unknown keys {sorted(wrong)}; valid: "
                          f"{sorted(EXPECT_KEYS)}")
    sim = from_mapping(SimConfig, _merge(base_sim or {}, data.get("sim") or {}),
                       key_path(where, "sim"))
    try:
        mode = PlayMode.parse(str(data.get("play_mode", "play_on")))
    except ValueError as exc:
        raise ConfigError(f"{key_path(where, 'play_mode')}: {exc}") from None
    formation = np.array(sim.kickoff_formation)
    pos = np.vstack([formation, -formation])
    heading = np.r_[np.zeros(N_PER_TEAM), np.full(N_PER_TEAM, np.pi)]
    for k, entry in enumerate(data.get("players") or []):
        w = key_path(where, f"players[{k}]")
        i = _index(entry, w)
        pos[i] = _vec(entry.get("pos"), f"{w}.pos")
        heading[i] = float(entry.get("heading", heading[i]))
    ball = data.get("ball") or {}
    owner = data.get("ball_owner")
    commands = []
    for k, entry in enumerate(data.get("commands") or []):
        w = key_path(where, f"commands[{k}]")
        try:
            kind = CommandKind.parse(str(entry.get("kind", "none")))
        except ValueError as exc:
            raise ConfigError(f"{w}.kind: {exc}") from None
        for c in range(int(entry.get("cycle", 0)), int(entry.get("until", entry.get("cycle", 0)))
                       + 1):
            commands.append(ScriptedCommand(c, _index(entry, w), kind,
                                            float(entry.get("power", 0.0)),
                                            float(entry.get("direction", 0.0))))
    return Scenario(
        name=str(data.get("name", path.stem)), description=str(data.get("description", "")),
        config=sim, play_mode=mode, pos=pos, heading=heading,
        ball_pos=_vec(ball.get("pos", [0.0, 0.0]), key_path(where, "ball.pos")),
        ball_vel=_vec(ball.get("vel", [0.0, 0.0]), key_path(where, "ball.vel")),
        ball_owner=-1 if owner is None else _index(owner, key_path(where, "ball_owner")),
        commands=tuple(commands), cycles=int(data.get("cycles", 10)),
        expect=dict(expect),
    )


def run_scenario(sc: Scenario, seed: int = 0) -> ScenarioRun:
    ref = Referee(sc.config, derive_streams(seed, 1)[0])
    ref.set_situation(sc.play_mode, sc.pos, sc.heading, sc.ball_pos, sc.ball_vel,
                      ball_owner=sc.ball_owner)
    by_cycle: dict[int, list[ScriptedCommand]] = {}
    for c in sc.commands:
        by_cycle.setdefault(c.cycle, []).append(c)
    states, modes, total = [], [ref.play_mode], 0.0
    for cycle in range(sc.cycles):
        cmd = Commands.idle(N_PLAYERS)
        for c in by_cycle.get(cycle, []):
            cmd.set(c.index, c.kind, c.power, c.direction)
        state = ref.step(cmd)
        total += state.reward
        states.append(state)
        if state.play_mode != modes[-1]:
            modes.append(state.play_mode)
    return ScenarioRun(states, modes, total)


def check_expectations(sc: Scenario, run: ScenarioRun) -> list[str]:
    """Compare a run with the scenario's ``expect`` block; returns what did not hold."""
    problems: list[str] = []
    exp, final = sc.expect, run.states[-1]
    if "modes" in exp:
        want = [PlayMode.parse(m) for m in exp["modes"]]
        got = iter(run.modes)
        if not all(any(m == g for g in got) for m in want):
            problems.append(f"play modes {[m.name.lower() for m in run.modes]} do not contain "
                            f"{exp['modes']} in order")
    if "final_mode" in exp and final.play_mode != PlayMode.parse(exp["final_mode"]):
        problems.append(f"final mode {final.play_mode.name.lower()} != {exp['final_mode']}")
    if "score" in exp and list(final.score) != list(exp["score"]):
        problems.append(f"score {list(final.score)} != {exp['score']}")
    if "reward_total" in exp and abs(run.reward_total - float(exp["reward_total"])) > 1e-9:
        problems.append(f"total reward {run.reward_total} != {exp['reward_total']}")
    if "ball_pos" in exp:
        want = np.asarray(exp["ball_pos"], dtype=float)
        tol = float(exp.get("ball_tolerance", 0.2))
        if float(np.hypot(*(final.ball_pos - want))) > tol:
            problems.append(f"ball at {final.ball_pos.round(2).tolist()}, expected "
                            f"{want.tolist()} +- {tol}")
    if "ball_vel_x_sign" in exp and np.sign(final.ball_vel[0]) != np.sign(exp["ball_vel_x_sign"]):
        problems.append(f"ball velocity x {final.ball_vel[0]:.3f} has the wrong sign")
    if "min_distance" in exp:
        spec = exp["min_distance"]
        side = Side.parse(spec["side"])
        team = final.pos[side * N_PER_TEAM:(side + 1) * N_PER_TEAM]
        d = np.hypot(*(team - final.ball_pos).T).min()
        if d < float(spec["distance"]) - 1e-6:
            problems.append(f"a {side.name.lower()} player is {d:.2f} m from the ball, "
                            f"expected >= {spec['distance']}")
    outside = (final.pos[:N_PER_TEAM, 0] > 0).any() or (final.pos[N_PER_TEAM:, 0] < 0).any()
    if exp.get("own_halves") and outside:
        problems.append("a player is outside his own half at the kick-off")
    return problems
