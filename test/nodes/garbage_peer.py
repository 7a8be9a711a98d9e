"""A hostile peer for the garbage test, run as a child process:

    python garbage_peer.py UNUM

It is the left team's player UNUM (its node is ``/psp/player_UNUM``, so the referee
binds its command topic to it), answering every cycle with a bad command
(``garbage_row``: NaN, inf, power out of range, an unknown kind), and with each
answer it also sends, on its own topic, messages the referee must drop: a wrong cycle,
an unknown uniform number (12), the right team's side, and bytes that are no command
at all (``MALFORMED``). Every ``BAD_STATE_EVERY`` cycles it also publishes world
states no referee sends (the next cycle with the ball at NaN, and bytes that are no
WorldState), which every player and the opponent must ignore: it is not the match's
referee. It ends on TIME_OVER (and is bounded: at most ``--timeout`` s).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import rclpy
from psp_ros_msgs.msg import PlayerCommand, WorldState

from psp_ros.ros import qos, topics
from psp_ros.ros.codec import (
    WorldStateEncoder,
    player_command_to_msg,
    world_state_from_serialized,
)
from psp_ros.sim.state import CommandKind, PlayMode, Side

WRONG_CYCLE_OFFSET = 1000
MALFORMED = b"\x00\x01\x00\x00\x07"  # a CDR header and one byte: too short for any command
BAD_STATE_EVERY = 50
STATE_READERS = 3  # the players process, the opponent and this peer's own subscription
NOT_A_STATE = bytes(range(255, -1, -1)) * 4  # no CDR_LE header: rclpy cannot read it either


def garbage_row(cycle: int) -> tuple[int, float, float]:
    """The bad command of the garbage player for ``cycle`` (kind, power, direction)."""
    k = cycle % 4
    if k == 0:
        return int(CommandKind.DASH), math.nan, 0.0  # rejected (NaN)
    if k == 1:
        return int(CommandKind.KICK), 50.0, math.inf  # rejected (inf)
    if k == 2:
        return int(CommandKind.DASH), 1.0e6, 0.5  # clamped (power out of range)
    return 9, 10.0, 0.0  # rejected (unknown kind)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("unum", type=int)
    parser.add_argument("--timeout", type=float, default=120.0)
    args = parser.parse_args(argv)
    unum = args.unum
    rclpy.init()
    node = rclpy.create_node(topics.player_node(unum), namespace=topics.NAMESPACE)
    own = node.create_publisher(PlayerCommand, topics.player_command(unum), qos.COMMAND_QOS)
    states = node.create_publisher(WorldState, topics.WORLD_STATE, qos.WORLD_STATE_PUB_QOS)
    encoder = WorldStateEncoder()
    state = {"last": -1, "sent": 0, "done": False, "bad_states": 0}

    def on_state(data: bytes) -> None:
        try:
            ws = world_state_from_serialized(data)
        except ValueError:  # its own bad world states, heard back
            return
        if ws.play_mode is PlayMode.TIME_OVER:
            state["done"] = True
            return
        if state["last"] < 0 and states.get_subscription_count() < STATE_READERS:
            return  # not yet: kick-off waits for this player, so every reader will hear them
        kind, power, direction = garbage_row(ws.cycle)
        real = player_command_to_msg(ws.cycle, Side.LEFT, unum, kind, power, direction)
        if ws.cycle > state["last"]:
            state["last"] = ws.cycle
            state["sent"] += 1
            own.publish(player_command_to_msg(ws.cycle + WRONG_CYCLE_OFFSET, Side.LEFT, unum,
                                              CommandKind.DASH, 50.0))
            own.publish(player_command_to_msg(ws.cycle, Side.LEFT, 12, CommandKind.DASH,
                                              50.0))
            own.publish(player_command_to_msg(ws.cycle, Side.RIGHT, unum, CommandKind.DASH,
                                              50.0))
            own.publish(MALFORMED)  # bytes are sent as they are (publish_raw)
            if ws.cycle % BAD_STATE_EVERY == 1:
                fake = ws.copy()
                fake.cycle += 1
                fake.ball_pos[0] = math.nan
                states.publish(encoder.encode(fake))
                states.publish(NOT_A_STATE)
                state["bad_states"] += 2
        own.publish(real)  # again for a republished cycle (before kick-off)

    node.create_subscription(WorldState, topics.WORLD_STATE, on_state, qos.WORLD_STATE_QOS,
                             raw=True)
    deadline = time.monotonic() + args.timeout
    try:
        while not state["done"] and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        print(f"garbage peer: answered {state['sent']} cycles, sent {state['bad_states']} "
              f"bad world states", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
