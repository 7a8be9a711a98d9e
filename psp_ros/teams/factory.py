"""Teams by name: the registered brains, and the planning teams with their options.

Importing this module imports every built-in team module, whose ``@register``
decorators fill ``TEAMS``; so anything that asks for a team by name goes through here.
"""

from __future__ import annotations

import difflib
from dataclasses import replace
from pathlib import Path

import numpy as np

from psp_ros.learning import LearnerConfig, load_learner_config
from psp_ros.sim.config import SimConfig
from psp_ros.teams import idle, non_planning, opponents  # noqa: F401  (registration)
from psp_ros.teams.base import TEAMS, Team
from psp_ros.teams.planning import PSPTeam, RandomPlansTeam, load_planning_config

PLANNING_TEAMS = ("psp", "random-plans")


def team_names() -> list[str]:
    """Every registered team name, sorted."""
    return sorted(TEAMS)


def make_team(name: str, config: SimConfig, rng: np.random.Generator) -> Team:
    """Build a registered team; an unknown name lists the valid ones."""
    try:
        factory = TEAMS[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(TEAMS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(
            f"unknown team {name!r}{hint}; valid teams: {', '.join(sorted(TEAMS))}"
        ) from None
    return factory(config, rng)


def build_team(name: str, config: SimConfig, rng: np.random.Generator, *,
               pool: str | Path | None = None, policy: str | Path | None = None,
               reset_trace: bool = False,
               learning: str | Path | LearnerConfig | None = None) -> Team:
    """A team by name, with the planning options (pool, saved policy, learner settings)."""
    if name in PLANNING_TEAMS:
        planning = load_planning_config()
        if pool is not None:
            planning = replace(planning, pool=str(Path(pool).resolve()))
        learner = learning if isinstance(learning, LearnerConfig) or learning is None \
            else load_learner_config(learning)
        cls = PSPTeam if name == "psp" else RandomPlansTeam
        return cls(config, rng, planning=planning, learner=learner, policy=policy,
                   reset_trace=reset_trace)
    if pool is not None or policy is not None or learning is not None:
        raise ValueError(f"--pool, --policy-in and --learning apply to psp and random-plans, "
                         f"not to {name!r}")
    return make_team(name, config, rng)
