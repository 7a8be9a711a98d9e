"""Hand-built world states for the plan-language tests (a uniquely named module, so
that importing it never clashes with another directory's helpers)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from psp_ros.plans import CompiledPlan, compile_plan, load_pool
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PLAYERS, PlayMode, WorldState
from psp_ros.teams.non_planning import ATTACKING, Style

Pos = tuple[float, float]


def build_state(
    players: Mapping[int, Pos] | None = None,
    ball: Pos = (0.0, 0.0),
    owner: int = -1,
    mode: PlayMode = PlayMode.PLAY_ON,
) -> WorldState:
    """A state with the given player positions (index -> (x, y)); everyone else stands
    on the touchline y = -34, ours at x = -50..-40, theirs at x = 40..50 (far from
    anything a test looks at, and at distinct places)."""
    pos = np.zeros((N_PLAYERS, 2))
    pos[:11, 0] = np.linspace(-50, -40, 11)
    pos[11:, 0] = np.linspace(40, 50, 11)
    pos[:, 1] = -34.0
    for index, xy in (players or {}).items():
        pos[index] = xy
    return WorldState(0, mode, (0, 0), np.array(ball, dtype=float), np.zeros(2), pos,
                      np.zeros((N_PLAYERS, 2)), np.zeros(N_PLAYERS), ball_owner=owner)


def shifted(style: Style, ball: np.ndarray) -> np.ndarray:
    """A team's formation shifted with the ball (own frame), keeper at home."""
    pos = np.array(style.formation) + np.array([style.shift_x, style.shift_y]) * ball
    pos[0] = style.formation[0]
    return pos


def midfield_state(ball: tuple[float, float], opponents: Style) -> WorldState:
    """Both teams in formation around the ball; our nearest field player has it."""
    b = np.array(ball)
    ours = shifted(ATTACKING, b)
    theirs = -shifted(opponents, -b)                 # their frame is ours turned by pi
    carrier = 1 + int(np.argmin(np.linalg.norm(ours[1:] - b, axis=1)))
    ours[carrier] = b
    pos = np.vstack([ours, theirs])
    return build_state({i: (float(x), float(y)) for i, (x, y) in enumerate(pos)}, ball, carrier)


POOL45 = Path(__file__).resolve().parents[2] / "config" / "plans" / "pool45"


def pool45(pitch: Pitch) -> list[CompiledPlan]:
    """The shipped 45-plan pool, compiled for ``pitch``."""
    return [compile_plan(p, pitch) for p in load_pool(POOL45)]


def match_states(home: str, seed: int, cycles: int = 900, every: int = 9
                 ) -> Iterator[tuple[int, WorldState]]:
    """(cycle, state) of every ``every``-th cycle of a headless match of ``home``
    against opp_a: states real play gives (ties, crowds, the ball anywhere), for
    comparing a computation with a reference. Each state is the match's own: read it
    before asking for the next."""
    from psp_ros.experiments.match import Match
    from psp_ros.sim.config import load_sim_config

    match = Match(home, "opp_a", load_sim_config(), seed)
    for cycle in range(cycles):
        state = match.step()
        if cycle % every == 0:
            yield cycle, state
