#!/usr/bin/env python3
"""An opponent team of your own, as a ROS 2 node: copy this file to start one.

It imports only rclpy and psp_ros_msgs (the topic contract, msg_schemas/), so it runs
anywhere those are installed, on another host too. It drives the right team's 11
players of a psp_ros match:

    psp-ros launch config/match.yaml --away external     # a match that waits for it
    python examples/opponent_node.py                     # this node, in another shell

(for a match launched with ``--namespace /m2``: ``python examples/opponent_node.py
--ros-args -r __ns:=/m2``),

or, in a running match, ``psp-ros swap-opponent external`` then start it (and
``psp-ros swap-opponent opp_a`` to hand back to a registered brain; stop this node then).

The contract it relies on (docs/ros.md, "Writing your own opponent node"):

- **Topics.** The referee publishes ``/psp/world_state`` (psp_ros_msgs/WorldState) once
  per cycle; this node answers each cycle with one ``/psp/right/command``
  (psp_ros_msgs/TeamCommand) carrying that ``cycle``, ``side`` = SIDE_RIGHT and 11
  commands, ``commands[i]`` for uniform number i + 1. QoS: reliable, volatile, keep last
  5, both ways. The names are relative to the match's namespace (``/psp``, or the one
  it was launched under): this node uses ``world_state`` and ``right/command`` in the
  namespace ``/psp``, which ``-r __ns:=/m2`` moves.
- **Lockstep.** The referee steps only when every node has answered the cycle (or after
  its ``lockstep_timeout``, 60 s: then this team plays a no-op, counted as a miss). It
  publishes a cycle again while it waits for someone: answer a repeated cycle with the
  same command again, never a cycle twice with different commands; ignore older cycles.
  Before the kick-off it repeats cycle 0 until every node has answered once.
- **TIME_OVER** (play mode 12) ends the match: stop answering (this node exits).
- **Frame and units.** World frame: metres, metres per cycle (a cycle is 100 ms of
  simulated time), radians; origin at the centre spot; +x toward the goal the *left*
  team attacks, so this (right) team attacks the goal at x = -length / 2 (-52.5 m);
  +y to the left when facing +x; angles counter-clockwise, heading 0 faces +x.
  ``players[11 + u - 1]`` is our uniform number u.
- **Commands.** DASH: ``power`` -100..100 accelerates along ``heading + direction``
  (``direction`` relative to the body; sideways and backwards are slower); TURN:
  ``direction`` is the turn moment, radians (the turn is smaller the faster the player
  moves); KICK: ``power`` 0..100 along ``heading + direction``, only when the ball is
  within the kickable distance (1.085 m centre to centre). Out-of-range values are
  clamped and NaN or infinite ones rejected (a no-op) by the referee, and counted.
- **Who may publish.** The referee takes ``/psp/right/command`` from the first node that
  publishes it in an ``external`` match; a second one is ignored and named as foreign.
"""

from __future__ import annotations

import math
import sys

import rclpy
from psp_ros_msgs.msg import PlayerCommand, PlayerState, TeamCommand, WorldState
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOCKSTEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
HALF_LENGTH = 52.5  # metres: our goal is at x = +52.5, theirs (our target) at x = -52.5
KICKABLE = 1.085  # metres, player centre to ball centre
TURN_ABOVE = 0.6  # radians off the target: turn first, then dash
# Where each of our players stands when not chasing the ball (x, y), our half is x > 0.
HOME = [(50.0, 0.0), (36.0, 15.0), (38.0, 5.0), (38.0, -5.0), (36.0, -15.0),
        (20.0, 20.0), (22.0, 6.0), (22.0, -6.0), (20.0, -20.0), (8.0, 8.0), (8.0, -8.0)]
THEIR_SET_PIECES = {1, 4, 6, 8}  # KICK_OFF_LEFT, KICK_IN_LEFT, CORNER_KICK_LEFT, GOAL_KICK_LEFT


def wrap(angle: float) -> float:
    """An angle in -pi..pi."""
    return math.atan2(math.sin(angle), math.cos(angle))


def go_to(player: PlayerState, x: float, y: float, power: float) -> tuple[int, float, float]:
    """Turn toward (x, y), or dash to it once facing it; nothing when there."""
    dx, dy = x - player.x, y - player.y
    if math.hypot(dx, dy) < 0.5:
        return PlayerCommand.KIND_NONE, 0.0, 0.0
    off = wrap(math.atan2(dy, dx) - player.heading)
    if abs(off) > TURN_ABOVE:
        speed = math.hypot(player.vx, player.vy)
        return PlayerCommand.KIND_TURN, 0.0, max(-math.pi, min(math.pi, off * (1 + 5 * speed)))
    return PlayerCommand.KIND_DASH, power, off


def team_commands(state: WorldState) -> list[tuple[int, float, float]]:
    """(kind, power, direction) for our 11 players: the one nearest the ball chases it
    and kicks it at their goal; the others hold their places; all wait back while the
    other team takes a set piece."""
    ours = state.players[11:]
    ball = state.ball
    near = min(range(1, 11), key=lambda i: math.hypot(ours[i].x - ball.x, ours[i].y - ball.y))
    out = []
    for i, p in enumerate(ours):
        if i == near and state.play_mode not in THEIR_SET_PIECES:
            if math.hypot(p.x - ball.x, p.y - ball.y) <= KICKABLE:
                aim = math.atan2(0.0 - p.y, -HALF_LENGTH - p.x)
                out.append((PlayerCommand.KIND_KICK, 100.0, wrap(aim - p.heading)))
            else:
                out.append(go_to(p, ball.x, ball.y, 100.0))
        else:
            out.append(go_to(p, *HOME[i], 60.0))
    return out


class ExampleOpponent(Node):
    """World state in, the right team's TeamCommand out, once per cycle."""

    def __init__(self) -> None:
        super().__init__("my_opponent", namespace="/psp")  # -r __ns:=/m2 moves it
        self.last_cycle = -1
        self.last_answer: TeamCommand | None = None
        # Relative names: in the node's namespace (/psp/right/command by default).
        self.pub = self.create_publisher(TeamCommand, "right/command", LOCKSTEP_QOS)
        self.create_subscription(WorldState, "world_state", self.on_state, LOCKSTEP_QOS)
        self.get_logger().info("example opponent ready: waiting for "
                               f"{self.resolve_topic_name('world_state')}")

    def on_state(self, state: WorldState) -> None:
        if state.cycle == self.last_cycle and self.last_answer is not None:
            self.pub.publish(self.last_answer)  # a repeated cycle: the same answer
            return
        if state.cycle < self.last_cycle:
            return  # an older cycle
        self.last_cycle = state.cycle
        if state.play_mode == WorldState.TIME_OVER:
            self.get_logger().info(f"time over at cycle {state.cycle}: "
                                   f"{state.score_left}-{state.score_right}")
            raise SystemExit(0)
        msg = TeamCommand(cycle=state.cycle, side=PlayerState.SIDE_RIGHT)
        for i, (kind, power, direction) in enumerate(team_commands(state)):
            msg.commands[i] = PlayerCommand(cycle=state.cycle, side=PlayerState.SIDE_RIGHT,
                                            unum=i + 1, kind=kind, power=float(power),
                                            direction=float(direction))
        self.last_answer = msg
        self.pub.publish(msg)


def main() -> int:
    rclpy.init()
    node = ExampleOpponent()
    try:
        rclpy.spin(node)
    except (SystemExit, KeyboardInterrupt):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
