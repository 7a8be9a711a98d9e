"""The headless match: referee and both team brains in one loop, no ROS.

Seeding: one match seed spawns, with numpy SeedSequence, the streams of the physics,
the left team and the right team (in that order), so a distributed match that spawns
the same way plays the same match.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from psp_ros.experiments.metrics import goals_per_100s
from psp_ros.sim.config import SimConfig
from psp_ros.sim.referee import Referee, match_streams
from psp_ros.sim.state import CYCLES_PER_SECOND, N_PER_TEAM, N_PLAYERS, Commands, Side, WorldState
from psp_ros.teams import Team, make_team


@dataclass(slots=True)
class MatchResult:
    """What a match produced. Rates are goals per 100 simulated seconds."""

    home: str
    away: str
    seed: int
    cycles: int
    score: tuple[int, int]
    goal_cycles: list[tuple[int, str]] = field(default_factory=list)
    command_stats: dict[str, int] = field(default_factory=dict)
    restarts: dict[str, int] = field(default_factory=dict)

    @property
    def seconds(self) -> float:
        return self.cycles / CYCLES_PER_SECOND

    def rate(self, side: Side = Side.LEFT) -> float:
        return goals_per_100s(self.score[side], self.cycles)


TeamSpec = str | Team | Callable[[np.random.Generator], Team]


def _team(spec: TeamSpec, config: SimConfig, rng: np.random.Generator) -> Team:
    if isinstance(spec, Team):
        return spec
    if isinstance(spec, str):
        return make_team(spec, config, rng)
    return spec(rng)


class Match:
    """A referee and two team brains stepping in lockstep.

    A team is given by name, as a Team, or as a factory taking the team's random
    stream (so custom teams are seeded exactly like named ones).
    """

    def __init__(self, home: TeamSpec, away: TeamSpec, config: SimConfig, seed: int) -> None:
        physics_rng, home_rng, away_rng = match_streams(seed)
        self.cfg = config
        self.seed = seed
        self.referee = Referee(config, physics_rng)
        self.home = _team(home, config, home_rng)
        self.away = _team(away, config, away_rng)
        self.state = self.referee.state()
        self._cmd = Commands.idle(N_PLAYERS)

    def step(self) -> WorldState:
        left = self.home.act(self.state)
        right = self.away.act(self.state.mirrored())
        cmd = self._cmd
        for arr, a, b in ((cmd.kind, left.kind, right.kind), (cmd.power, left.power, right.power),
                          (cmd.direction, left.direction, right.direction)):
            arr[:N_PER_TEAM] = a
            arr[N_PER_TEAM:] = b
        self.state = self.referee.step(cmd)
        return self.state

    def run(self, cycles: int, on_cycle: Callable[[WorldState], None] | None = None
            ) -> MatchResult:
        for _ in range(cycles):
            state = self.step()
            if on_cycle is not None:
                on_cycle(state)
            if self.referee.finished:
                break
        return self.result()

    def result(self) -> MatchResult:
        ref = self.referee
        st = ref.stats
        return MatchResult(
            home=self.home.name, away=self.away.name, seed=self.seed, cycles=ref.cycle,
            score=(ref.score[0], ref.score[1]),
            goal_cycles=[(c, s.name.lower()) for c, s in st.goals],
            command_stats=st.commands.as_dict(),
            restarts={"kick_ins": st.kick_ins, "corner_kicks": st.corner_kicks,
                      "goal_kicks": st.goal_kicks, "drop_balls": st.drop_balls},
        )


def play(home: str, away: str, seconds: float, seed: int, config: SimConfig) -> MatchResult:
    """Play ``seconds`` of simulated time headless and return the result."""
    match = Match(home, away, config, seed)
    return match.run(round(seconds * CYCLES_PER_SECOND))
