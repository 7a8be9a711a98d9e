"""The typed base of every team brain, and the registry of team names."""

from __future__ import annotations

import abc
import pickle
from collections.abc import Callable
from typing import ClassVar

import numpy as np

from psp_ros.sim.config import SimConfig
from psp_ros.sim.state import Commands, WorldState


class Team(abc.ABC):
    """A brain that commands 11 players.

    ``act`` receives the world in the team's own frame (it attacks +x; indices 0..10 are
    its players, see WorldState.mirrored) and returns one command per player. A team
    must answer for every legal state, for all 11 players, without raising: the
    conformance test in test/teams checks this for every registered team.
    """

    name: ClassVar[str] = "team"

    def __init__(self, config: SimConfig, rng: np.random.Generator) -> None:
        self.cfg = config
        self.rng = rng

    #: Attributes a copy of the team rebuilds from its configuration (a plan pool, say):
    #: left out of ``save_state``, kept by ``load_state``.
    REBUILT: ClassVar[tuple[str, ...]] = ()

    def save_state(self) -> bytes:
        """Everything the team carries from one cycle to the next (its stream, a plan in
        progress, a learner), as bytes for a checkpoint file; what ``REBUILT`` names is
        not in it. ``load_state`` on a copy built the same way (same config, same seed)
        makes that copy this team, bit for bit."""
        state = dict(self.__getstate__())
        for name in self.REBUILT:
            state.pop(name, None)
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    def load_state(self, data: bytes) -> None:
        """Continue from ``save_state``'s bytes (this team's own checkpoint)."""
        state = pickle.loads(data)  # a node's own checkpoint file
        kept = {name: getattr(self, name) for name in self.REBUILT}
        self.__setstate__({**state, **kept})

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def reset(self) -> None:  # noqa: B027 - optional hook, most teams keep no state
        """Forget any state kept between cycles (a new match starts)."""

    @abc.abstractmethod
    def act(self, obs: WorldState) -> Commands:
        """Commands for the 11 players in the state ``obs`` (own frame)."""

    def act_for(self, obs: WorldState, i: int) -> tuple[int, float, float]:
        """Player i's (0..10) ``(kind, power, direction)``: row i of ``act(obs)``, exactly.

        A player node needs only its own row. A team may compute less for it, as long
        as the row is bit for bit ``act``'s and the team's state (its stream, plan
        progress, learner) moves on exactly as ``act`` moves it, so that eleven copies
        that each call ``act_for`` for their own player stay the headless team
        (test/teams/test_act_for.py). This default computes every row.
        """
        cmd = self.act(obs)
        return int(cmd.kind[i]), float(cmd.power[i]), float(cmd.direction[i])


TeamFactory = Callable[[SimConfig, np.random.Generator], Team]
TEAMS: dict[str, TeamFactory] = {}


def register(name: str) -> Callable[[type[Team]], type[Team]]:
    """Class decorator: make a team available by name (CLI, configs, opponent nodes)."""

    def wrap(cls: type[Team]) -> type[Team]:
        cls.name = name
        TEAMS[name] = cls
        return cls

    return wrap
