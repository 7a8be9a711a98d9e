"""The brain a player node runs: a pluggable object between the world state and one command.

A player node only translates messages; what it does with a world state is a
``PlayerBrain``. ``TeamBrain`` wraps any ``Team`` (the non-planning team, the PSP
planning team, ...): the node's own copy of the team, with the same seeded stream the
headless ``Match`` gives the home team, reads the whole state and gives this player's
command (``Team.act_for``: the row ``act`` would give it, computing only what that
row needs, while the team's decisions and learning run in full), so 11 player
processes reproduce the headless match exactly.
A team that has a ``status()`` method (the planning teams: a ``PlanningStatus``, with
the decision index, plan, theta and learner digest) gets it published as PlanStatus;
others publish none.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from psp_ros.sim.config import SimConfig
from psp_ros.sim.referee import AWAY_STREAM, HOME_STREAM, match_streams
from psp_ros.sim.state import UNUMS, WorldState
from psp_ros.teams import Team, build_team, make_team
from psp_ros.teams.factory import PLANNING_TEAMS
from psp_ros.teams.planning import PlanningStatus

IDLE = "idle"  # the team that answers NONE at once (psp_ros.teams.idle): benchmarks


@runtime_checkable
class PlayerBrain(Protocol):
    """What a player node asks of its brain, once per cycle."""

    def act(self, state: WorldState) -> tuple[int, float, float]:
        """The ``(kind, power, direction)`` of this player for ``state`` (world frame)."""

    def status(self) -> PlanningStatus | None:
        """The learner's status for PlanStatus (its fields as the message's), or None."""

    def decision_index(self) -> int | None:
        """The status's ``decision_index``, cheaply (asked every cycle; the full status,
        with its learner digest, only when this changes), or None without a status."""

    def save_policy(self, path: str) -> bool:
        """Write the learned policy (a legacy policy YAML); False if there is none."""

    def save_state(self) -> bytes:
        """The brain's state between cycles, for the node's checkpoint."""

    def load_state(self, data: bytes) -> None:
        """Continue from ``save_state``'s bytes."""


class TeamBrain:
    """One player's view of a team brain: the team decides, this player gives its row."""

    def __init__(self, team: Team, unum: int) -> None:
        if unum not in UNUMS:
            raise ValueError(f"uniform number {unum} out of range {UNUMS[0]}..{UNUMS[-1]}")
        self.team = team
        self.unum = unum
        self._i = unum - 1
        self._status = getattr(team, "status", None)
        self._chooser = getattr(team, "chooser", None)  # a planning team's: it learns

    def act(self, state: WorldState) -> tuple[int, float, float]:
        return self.team.act_for(state, self._i)

    def status(self) -> PlanningStatus | None:
        return self._status() if self._status is not None else None

    def decision_index(self) -> int | None:
        if self._status is None or self._chooser is None:
            return None
        return self._chooser.decisions

    def save_state(self) -> bytes:
        return self.team.save_state()

    def load_state(self, data: bytes) -> None:
        self.team.load_state(data)

    def save_policy(self, path: str) -> bool:
        """Write the team's learned policy (a legacy policy YAML); False if it has none."""
        from psp_ros.learning import PSPLearner

        if not isinstance(self._chooser, PSPLearner):
            return False
        self.team.save_policy(path)
        return True


def team_stream(seed: int, stream: int) -> np.random.Generator:
    """The generator ``Match`` gives the home (1) or away (2) team for ``seed``."""
    return match_streams(seed)[stream]


def make_home_team(name: str, config: SimConfig, seed: int, pool: str = "",
                   learning: str = "", policy: str = "", reset_trace: bool = False) -> Team:
    """The left team exactly as the headless ``Match(name, ..., seed)`` builds it.

    ``pool`` (a plan pool), ``learning`` (a learner YAML) and ``policy`` (a saved
    legacy policy, with ``reset_trace``) apply to the planning teams only, as
    ``psp_ros.teams.build_team`` takes them; empty: the defaults of
    config/planning.yaml and config/learning.yaml, and a fresh policy.
    """
    rng = team_stream(seed, HOME_STREAM)
    if not pool and not learning and not policy:
        return make_team(name, config, rng)
    if name not in PLANNING_TEAMS:
        raise ValueError(f"pool, learning and policy apply to {' and '.join(PLANNING_TEAMS)}, "
                         f"not to team {name!r}")
    return build_team(name, config, rng, pool=pool or None, learning=learning or None,
                      policy=policy or None, reset_trace=reset_trace)


def make_away_team(name: str, config: SimConfig, seed: int) -> Team:
    """The right team exactly as the headless ``Match(..., name, seed)`` builds it."""
    return make_team(name, config, team_stream(seed, AWAY_STREAM))


def make_player_brain(name: str, config: SimConfig, seed: int, unum: int, pool: str = "",
                      learning: str = "", policy: str = "",
                      reset_trace: bool = False) -> PlayerBrain:
    """Player ``unum``'s brain: its own copy of team ``name`` (``idle`` too, whose
    ``act_for`` answers NONE without reading the state)."""
    return TeamBrain(make_home_team(name, config, seed, pool, learning, policy, reset_trace),
                     unum)
