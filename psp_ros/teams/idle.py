"""``idle``: eleven players who never move or kick.

A reference: what an opponent's defending costs is our goal rate against it beside our
rate against nobody in the way (docs/experiments.md, "Teams"). The player and opponent nodes answer
for it at once, without a world model (the benchmarks' transport ceiling).
"""

from __future__ import annotations

from psp_ros.sim.state import N_PER_TEAM, CommandKind, Commands, WorldState
from psp_ros.teams.base import Team, register


@register("idle")
class IdleTeam(Team):
    """Every player's command is NONE, every cycle."""

    def act(self, obs: WorldState) -> Commands:
        return Commands.idle(N_PER_TEAM)

    def act_for(self, obs: WorldState, i: int) -> tuple[int, float, float]:
        return int(CommandKind.NONE), 0.0, 0.0
