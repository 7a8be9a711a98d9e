"""A node that is not part of the match but publishes on its topics, run as a child:

    python stray_peer.py [--commands] [--replay] [--timeout S]

It is the mistakes of issue 29 in one process, a node named ``/psp/stray``:
- ``--commands``: it answers every world state with a valid command for left player
  ``STRAY_UNUM`` (dash backwards, full power) and a valid TeamCommand for the right
  team (every player dashing), racing the real player and opponent;
- ``--replay``: with every world state of cycle c it also publishes that state again
  as cycle c + ``REPLAY_OFFSET``, as a bag replayed into the wrong domain would send
  states of another timeline: players that answered it would jump ahead of the
  referee and then ignore its real cycles.
It ends on TIME_OVER (bounded by ``--timeout``) and prints what it sent.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

import rclpy
from psp_ros_msgs.msg import PlayerCommand, TeamCommand, WorldState

from psp_ros.ros import qos, topics
from psp_ros.ros.codec import (
    WorldStateEncoder,
    player_command_to_msg,
    team_commands_to_msg,
    world_state_from_serialized,
)
from psp_ros.sim.state import N_PER_TEAM, CommandKind, Commands, PlayMode, Side

STRAY_UNUM = 3
STRAY_NODE = "stray"
REPLAY_OFFSET = 100_000  # far past any test match's cycles: never one the referee sends


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--commands", action="store_true")
    parser.add_argument("--replay", action="store_true")
    parser.add_argument("--timeout", type=float, default=240.0)
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node(STRAY_NODE, namespace=topics.NAMESPACE)
    player = node.create_publisher(PlayerCommand, topics.player_command(STRAY_UNUM),
                                   qos.COMMAND_QOS)
    team = node.create_publisher(TeamCommand, topics.RIGHT_COMMAND, qos.COMMAND_QOS)
    states = node.create_publisher(WorldState, topics.WORLD_STATE, qos.WORLD_STATE_PUB_QOS) \
        if args.replay else None
    encoder = WorldStateEncoder()
    dash = Commands.idle(N_PER_TEAM)
    dash.kind[:] = int(CommandKind.DASH)
    dash.power[:] = 100.0
    sent = {"commands": 0, "replayed": 0}
    done = []
    last = [-1]

    def on_state(data: bytes) -> None:
        state = world_state_from_serialized(data)
        if state.cycle >= REPLAY_OFFSET or state.cycle <= last[0]:
            return  # its own replay, or a cycle already answered
        if last[0] < 0:
            print(f"stray heard cycle {state.cycle}", flush=True)
        last[0] = state.cycle
        if state.play_mode is PlayMode.TIME_OVER:
            done.append(True)
            return
        if args.commands:
            player.publish(player_command_to_msg(state.cycle, Side.LEFT, STRAY_UNUM,
                                                 CommandKind.DASH, 100.0, math.pi))
            team.publish(team_commands_to_msg(state.cycle, Side.RIGHT, dash))
            sent["commands"] += 1
        if states is not None:
            states.publish(encoder.encode(dataclasses.replace(
                state, cycle=state.cycle + REPLAY_OFFSET)))
            sent["replayed"] += 1

    node.create_subscription(WorldState, topics.WORLD_STATE, on_state, qos.WORLD_STATE_QOS,
                             raw=True)
    deadline = time.monotonic() + args.timeout
    while not done and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    print(f"stray sent {sent['commands']} command pairs and {sent['replayed']} replayed "
          f"states", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if done else 1


if __name__ == "__main__":
    sys.exit(main())
