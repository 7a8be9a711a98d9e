"""The opponent node: one brain drives the right team's 11 players.

    python -m psp_ros.ros.opponent_node --ros-args -p team:=opp_a -p seed:=1

The team acts on the mirrored world state (it attacks +x in its own frame, like
every team), with the away stream of the match seed, exactly as in the headless
``Match``; command directions are body-relative, so they need no conversion.
Swapping opponents mid-match is stopping this node and starting another.
"""

from __future__ import annotations

if __name__ == "__main__":  # before the imports below: a stop while they run is quiet
    from psp_ros.ros.boot import quiet_early_stops

    quiet_early_stops()

import sys
from typing import Any

from psp_ros_msgs.msg import TeamCommand

from psp_ros.ros import qos, topics
from psp_ros.ros.brain import IDLE, make_away_team
from psp_ros.ros.codec import team_commands_to_serialized
from psp_ros.ros.node_params import OpponentParams, params_help
from psp_ros.ros.params import declare_record
from psp_ros.ros.runtime import LockstepResponder, node_parser, run_node_program
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import N_PER_TEAM, Commands, Side, WorldState

PARAMS = OpponentParams.specs()  # names, defaults, ranges: psp_ros.ros.node_params


class OpponentNode(LockstepResponder):
    """World state in, the right team's TeamCommand out."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(topics.OPPONENT_NODE, **kwargs)
        p = declare_record(self, OpponentParams)
        self.p = p
        self.team = None if p.team == IDLE else make_away_team(
            p.team, load_sim_config(p.sim_config or None), p.seed)
        self._idle = Commands.idle(N_PER_TEAM)
        self.respond_on(self.create_publisher(TeamCommand, topics.RIGHT_COMMAND,
                                              qos.COMMAND_PUB_QOS), p.exit_on_time_over)
        self.get_logger().info(f"opponent {p.team} ready")
        self.first_cycle: int | None = None
        if p.checkpoint_dir:
            self.keep_checkpoints(p.checkpoint_dir, p.checkpoint_every,
                                  f"opponent team {p.team} seed {p.seed} sim {p.sim_config!r}")

    def save_state(self) -> bytes:
        return b"" if self.team is None else self.team.save_state()

    def load_state(self, data: bytes) -> None:
        if self.team is not None:
            self.team.load_state(data)

    def answer(self, state: WorldState) -> bytes:
        """The right team's TeamCommand for ``state``, as ready CDR bytes (tested equal to
        ``team_commands_to_msg``'s message)."""
        if self.first_cycle is None:
            # Where a swapped-in opponent took over: its brain's first cycle (its
            # command for it may still come too late and count as a miss).
            self.first_cycle = state.cycle
            self.get_logger().info(f"opponent {self.p.team} plays from cycle {state.cycle}")
        commands = self._idle if self.team is None else self.team.act(state.mirrored())
        return team_commands_to_serialized(state.cycle, Side.RIGHT, commands)


def main(args: list[str] | None = None) -> int:
    parser = node_parser("psp-ros-opponent", __doc__.splitlines()[0],
                         params_help(PARAMS, "config/nodes/opponent.yaml"))
    return run_node_program(parser, lambda _: [OpponentNode()], args)


if __name__ == "__main__":
    sys.exit(main())
