"""A publisher or echo peer for the message round-trip tests, run as a child process.

    python ros_peer.py publish TYPE TOPIC [--linger S]
    python ros_peer.py echo TYPE TOPIC OUT.json [--timeout S]

``publish`` sends ``SAMPLES[TYPE]()`` once with reliable, transient-local QoS and
keeps serving late subscribers for ``--linger`` seconds. ``echo`` waits for one
message and writes it as JSON (``to_jsonable``) to OUT.json; it exits 2 if none
arrives within ``--timeout`` seconds. Both are bounded, so a peer never outlives
a test even if its parent dies.

The sample builders fill every field with a distinctive value (no two players or
commands alike, non-dyadic floats, integers near their type limits) so the test
can tell a dropped, swapped or truncated field from a correct one.
"""

from __future__ import annotations

import argparse
import array
import json
import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import rclpy
from psp_ros_msgs.msg import PlanStatus, TeamCommand, WorldState
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def sample_world_state() -> WorldState:
    msg = WorldState()
    msg.header.stamp.sec = 123
    msg.header.stamp.nanosec = 400_000_000
    msg.header.frame_id = "psp_pitch"
    msg.cycle = 1234
    msg.play_mode = WorldState.CORNER_KICK_RIGHT
    msg.mode_cycle = 1201
    msg.score_left = 3
    msg.score_right = 65535
    msg.sim_time = 123.4
    msg.ball.x = -12.3
    msg.ball.y = 7.1
    msg.ball.vx = 0.37
    msg.ball.vy = -1.06
    msg.ball_owner = 17
    msg.reward = -0.1
    for i, p in enumerate(msg.players):
        p.side = i // 11
        p.unum = i % 11 + 1
        p.x = -50.3 + 4.7 * i
        p.y = 33.1 - 3.1 * i
        p.vx = 0.01 * (i + 1)
        p.vy = -0.013 * (i + 2)
        p.heading = -3.1 + 0.29 * i
    return msg


def sample_team_command() -> TeamCommand:
    msg = TeamCommand()
    msg.cycle = 4_000_000_001
    msg.side = 1
    for i, c in enumerate(msg.commands):
        c.cycle = 4_000_000_001 - i  # each distinct, though senders repeat msg.cycle
        c.side = 1
        c.unum = i + 1
        c.kind = i % 4
        c.power = -99.9 + 17.3 * i
        c.direction = -math.pi + 0.57 * i
    return msg


def sample_plan_status() -> PlanStatus:
    msg = PlanStatus()
    msg.header.stamp.sec = 77
    msg.header.stamp.nanosec = 900_000_000
    msg.side = 0
    msg.unum = 9
    msg.decision_index = 2**63 + 12345
    msg.plan_id = 41
    msg.plan_name = "give_and_go_right_wing"
    msg.stage = 3
    msg.theta = array.array("d", [0.1, -2.5e-7, 1e300, -math.inf, 0.0, -0.0, 3.3])
    msg.digest = "9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08"
    return msg


SAMPLES: dict[str, Callable[[], Any]] = {
    "WorldState": sample_world_state,
    "TeamCommand": sample_team_command,
    "PlanStatus": sample_plan_status,
}


def to_jsonable(value: Any) -> Any:
    """Every field of a message, recursively, as JSON-compatible values."""
    if hasattr(value, "get_fields_and_field_types"):
        return {name: to_jsonable(getattr(value, name))
                for name in value.get_fields_and_field_types()}
    if hasattr(value, "tolist"):  # array.array (sequences) or numpy (fixed-size arrays)
        return value.tolist()
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    return value


# Transient local: a subscriber that joins after the single publish still gets it.
QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                 reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


def publish(type_name: str, topic: str, linger: float) -> int:
    sample = SAMPLES[type_name]()
    rclpy.init()
    node = rclpy.create_node(f"psp_test_publisher_{os.getpid()}")
    try:
        node.create_publisher(type(sample), topic, QOS).publish(sample)
        deadline = time.monotonic() + linger
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def echo(type_name: str, topic: str, out: str, timeout: float) -> int:
    msg_type = type(SAMPLES[type_name]())
    received: list[Any] = []
    rclpy.init()
    node = rclpy.create_node(f"psp_test_echo_{os.getpid()}")
    try:
        node.create_subscription(msg_type, topic, received.append, QOS)
        deadline = time.monotonic() + timeout
        while not received and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    if not received:
        print(f"echo: no {type_name} on {topic} within {timeout} s", file=sys.stderr)
        return 2
    tmp = f"{out}.tmp"
    with open(tmp, "w") as f:
        json.dump(to_jsonable(received[0]), f)
    os.replace(tmp, out)  # the reader never sees a half-written file
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    roles = parser.add_subparsers(dest="role", required=True)
    pub = roles.add_parser("publish")
    pub.add_argument("type", choices=sorted(SAMPLES))
    pub.add_argument("topic")
    pub.add_argument("--linger", type=float, default=30.0)
    sub = roles.add_parser("echo")
    sub.add_argument("type", choices=sorted(SAMPLES))
    sub.add_argument("topic")
    sub.add_argument("out")
    sub.add_argument("--timeout", type=float, default=20.0)
    args = parser.parse_args(argv)
    if args.role == "publish":
        return publish(args.type, args.topic, args.linger)
    return echo(args.type, args.topic, args.out, args.timeout)


if __name__ == "__main__":
    sys.exit(main())
