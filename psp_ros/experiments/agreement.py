"""Eleven brains, one mind: the left team as 11 independent planning-team copies.

This is the distributed team in one process: copy i holds its own chooser (learner),
sees the world through its own (optionally noisy) observation and commands only
player i. Nothing passes between the copies. Decisions are taken from ``decide_on``:
"shared", the referee's announced state that every player receives, or "local", each
copy's own noisy view; the agreement measured here shows why the shared part is the
one to decide on.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from psp_ros.sim.config import SimConfig
from psp_ros.sim.observation import observe
from psp_ros.sim.referee import derive_streams
from psp_ros.sim.state import N_PER_TEAM, Commands, WorldState
from psp_ros.teams.base import Team
from psp_ros.teams.planning import PlanningTeam

DECIDE_ON = ("shared", "local")


@dataclass(slots=True)
class Agreement:
    """How often the 11 copies agreed."""

    cycles: int = 0
    cycles_agreed: int = 0  # all 11 running the same plan (or none) at the same stage

    @property
    def rate(self) -> float:
        return self.cycles_agreed / self.cycles if self.cycles else 1.0


class ElevenBrains(Team):
    """A left team made of 11 copies of a planning team, one per player."""

    name = "eleven-brains"

    def __init__(self, config: SimConfig, rng: np.random.Generator,
                 make_brain: Callable[[np.random.Generator], PlanningTeam],
                 noise_seed: int = 0, decide_on: str = "shared") -> None:
        if decide_on not in DECIDE_ON:
            raise ValueError(f"decide_on must be one of {DECIDE_ON}, got {decide_on!r}")
        super().__init__(config, rng)
        # Every copy starts from the same stream state: the shared seed of the team.
        self.brains = [make_brain(copy.deepcopy(rng)) for _ in range(N_PER_TEAM)]
        self.noise = derive_streams(noise_seed, N_PER_TEAM)
        self.decide_on = decide_on
        self.agreement = Agreement()

    def act(self, obs: WorldState) -> Commands:
        cmd = Commands.idle()
        for i, brain in enumerate(self.brains):
            local = observe(obs, i, self.cfg.observation, self.noise[i])
            row = brain.act(local, shared=obs if self.decide_on == "shared" else local)
            cmd.kind[i], cmd.power[i], cmd.direction[i] = row.kind[i], row.power[i], \
                row.direction[i]
        plans = {(-1, -1) if b.run is None else (b.run.index, b.run.stage) for b in self.brains}
        self.agreement.cycles += 1
        self.agreement.cycles_agreed += len(plans) == 1
        return cmd

    def digests(self) -> list[str]:
        return [b.chooser.state_digest() for b in self.brains]
