"""A player node: one uniform number of the left team, with its own brain.

    python -m psp_ros.ros.player_node --ros-args -p unum:=7 -p team:=non-planning -p seed:=1

On every world state it builds the domain state, asks its ``PlayerBrain`` for its
command and publishes it with the cycle it answers. Each cycle is answered once: a
republished cycle (the referee does that before kick-off) gets the same command
again without asking the brain, so the brain sees exactly the sequence of states the
headless match gives it. PlanStatus is published only when the brain reports one
and its decision index has changed.

``python -m psp_ros.ros.players_node`` hosts several of these nodes in one process.
"""

from __future__ import annotations

import array
import sys
from typing import Any

from psp_ros_msgs.msg import PlanStatus, PlayerCommand
from psp_ros_msgs.msg import WorldState as WorldStateMsg

from psp_ros.ros import qos, topics
from psp_ros.ros.brain import PlayerBrain, brain_names, make_player_brain
from psp_ros.ros.codec import player_command_to_msg, world_state_from_serialized
from psp_ros.ros.params import SEED_MAX, ParamSpec, declare_all
from psp_ros.ros.runtime import PspNode, run_nodes
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import PlayMode, Side

PARAMS = (
    ParamSpec("unum", 1, "uniform number of this player (left team)", range=(1, 11)),
    ParamSpec("team", "non-planning", "team brain this player runs its copy of (or idle)",
              choices=brain_names),
    ParamSpec("seed", 1, "match seed (the home team's stream is derived from it)",
              range=(0, SEED_MAX)),
    ParamSpec("sim_config", "", "simulator YAML file; empty for config/sim.yaml"),
    ParamSpec("exit_on_time_over", True, "end the node when the referee reports TIME_OVER"),
)


class PlayerNode(PspNode):
    """World state in, this player's PlayerCommand (and PlanStatus) out."""

    def __init__(self, brain: PlayerBrain | None = None, **kwargs: Any) -> None:
        unum = kwargs.pop("unum", None)
        name = topics.player_node(unum) if unum is not None else "player"
        if unum is not None:
            from rclpy.parameter import Parameter

            overrides = list(kwargs.pop("parameter_overrides", []))
            overrides.append(Parameter("unum", value=int(unum)))
            kwargs["parameter_overrides"] = overrides
        super().__init__(name, **kwargs)
        p = declare_all(self, PARAMS)
        self.p = p
        self.unum = int(p["unum"])
        if brain is None:
            brain = make_player_brain(p["team"], load_sim_config(p["sim_config"] or None),
                                      p["seed"], self.unum)
        self.brain = brain
        self._last_cycle = -1
        self._last_decision: Any = None
        self._cmd_msg = PlayerCommand()
        self._pub = self.create_publisher(PlayerCommand, topics.player_command(self.unum),
                                          qos.COMMAND_QOS)
        self._pub_status = self.create_publisher(PlanStatus, topics.player_status(self.unum),
                                                 qos.STATUS_QOS)
        self.create_subscription(WorldStateMsg, topics.WORLD_STATE, self._on_state,
                                 qos.WORLD_STATE_QOS, raw=True)
        self.bad_states = 0

    def _on_state(self, data: bytes) -> None:
        try:
            state = world_state_from_serialized(data)
        except ValueError as exc:
            self.bad_states += 1
            self.get_logger().warning(f"bad world state dropped: {exc}")
            return
        cycle = state.cycle
        if cycle <= self._last_cycle:
            if cycle == self._last_cycle:
                self._pub.publish(self._cmd_msg)  # a republished cycle: the same answer
            return
        self._last_cycle = cycle
        if state.play_mode is PlayMode.TIME_OVER:
            if self.p["exit_on_time_over"]:
                self.finish()
            return
        kind, power, direction = self.brain.act(state)
        self._pub.publish(player_command_to_msg(cycle, Side.LEFT, self.unum, kind, power,
                                                direction, self._cmd_msg))
        status = self.brain.status()
        if status is not None and status.get("decision_index") != self._last_decision:
            self._last_decision = status.get("decision_index")
            self._pub_status.publish(self._status_msg(cycle, status))

    def _status_msg(self, cycle: int, status: dict[str, Any]) -> PlanStatus:
        m = PlanStatus()
        m.header.stamp.sec, tenths = divmod(cycle, 10)
        m.header.stamp.nanosec = tenths * 100_000_000
        m.side = int(Side.LEFT)
        m.unum = self.unum
        m.decision_index = int(status.get("decision_index", 0))
        m.plan_id = int(status.get("plan_id", -1))
        m.plan_name = str(status.get("plan_name", ""))
        m.stage = int(status.get("stage", -1))
        m.theta = array.array("d", [float(v) for v in status.get("theta", ())])
        m.digest = str(status.get("digest", ""))
        return m


def main(args: list[str] | None = None) -> int:
    return run_nodes("player", lambda: [PlayerNode()], args)


if __name__ == "__main__":
    sys.exit(main())
