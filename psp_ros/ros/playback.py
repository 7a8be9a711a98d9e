"""Playing a bag back: what is played where, with which QoS and when (no graph here).

``psp-ros bag play`` (psp_ros.cli.bag_play) reads a bag with ``rosbags`` and publishes
its CDR bytes as they were recorded; this module holds its rules, tested without ROS:

- the match namespace of a bag is the prefix of its world-state topic
  (``match_namespace``), and ``--namespace NS`` moves every topic under it to NS, the
  match's clock to NS's clock topic (``renamed``);
- each topic is published with the QoS its writers had (the bag's
  ``offered_qos_profiles``, ``playback_qos``), as ``ros2 bag play`` does;
- a message recorded at stamp t is due ``(t - first) / rate`` seconds after the start
  (``Pace``), and ``--clock`` publishes the bag time of that moment (``Pace.bag_time``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from psp_ros.ros import topics

WORLD_STATE_TYPE = "psp_ros_msgs/msg/WorldState"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
CLOCK_PERIOD_S = 0.025  # --clock: 40 Hz of wall time, ros2 bag play's default


def match_namespace(connections: Iterable[Any]) -> str | None:
    """The namespace of the match a bag recorded: the prefix of its world-state topic
    (``/psp`` for ``/psp/world_state``); None when the bag has no world state (or
    several, of different matches: then no one namespace is the bag's)."""
    found = {c.topic.rsplit("/", 1)[0] or "/" for c in connections
             if c.msgtype == WORLD_STATE_TYPE
             and c.topic.rsplit("/", 1)[-1] == topics.WORLD_STATE}
    return found.pop() if len(found) == 1 else None


def renamed(topic: str, source: str | None, target: str | None) -> str:
    """Where ``topic`` of a bag recorded under match namespace ``source`` is played
    when ``--namespace target`` is given: a topic under ``source`` under ``target``,
    the match's clock topic on ``target``'s (``/clock`` for ``/psp``), anything else
    (``/diagnostics``, ``/rosout``) where it was. Without a target, or a source, as
    recorded."""
    if target is None or source is None or source == target:
        return topic
    if topic == topics.clock_topic(source):
        return topics.clock_topic(target)
    prefix = source.rstrip("/") + "/"
    if topic.startswith(prefix):
        return target.rstrip("/") + "/" + topic[len(prefix):]
    return topic


def playback_qos(offered: Iterable[Any]) -> QoSProfile:
    """A writer's QoS for a topic whose recorded writers offered ``offered`` (rosbags
    ``Qos`` values): reliable unless one of them was best effort, transient local
    (latched) only if all were, the deepest of their histories (KEEP_ALL if one kept
    all). A topic with no profile in the bag gets a reliable, volatile 10-deep writer
    (ros2 bag play's default)."""
    offered = list(offered)
    if not offered:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    reliable = all(q.reliability.name == "RELIABLE" for q in offered)
    latched = all(q.durability.name == "TRANSIENT_LOCAL" for q in offered)
    keep_all = any(q.history.name == "KEEP_ALL" for q in offered)
    depth = max(max(int(q.depth) for q in offered), 1)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def select_topics(recorded: Iterable[str], wanted: Iterable[str],
                  namespace: str | None) -> tuple[list[str], list[str]]:
    """(the bag's topics that ``wanted`` names, the names it has no topic for). A
    wanted name is a topic of the bag as recorded (``/psp/world_state``) or relative to
    the bag's match namespace (``world_state``, ``left/player_3/command``; ``clock`` is
    the match's clock topic)."""
    recorded = set(recorded)
    chosen: list[str] = []
    unknown: list[str] = []
    for name in wanted:
        if name.startswith("/") or namespace is None:
            full = name
        elif name == "clock":  # the match's clock: /clock for /psp, NS/clock for another
            full = topics.clock_topic(namespace)
        else:
            full = topics.qualified(name, namespace)
        if full in recorded:
            if full not in chosen:
                chosen.append(full)
        else:
            unknown.append(name)
    return chosen, unknown


@dataclass
class Pace:
    """When each recorded message is due: the bag's time ``first`` (ns) is played at
    the monotonic time ``start`` (s), and bag time runs ``rate`` times as fast as the
    wall clock."""

    first: int
    start: float
    rate: float = 1.0

    def __post_init__(self) -> None:
        if not self.rate > 0.0:
            raise ValueError(f"a playback rate is > 0, got {self.rate}")

    def due(self, stamp: int) -> float:
        """The monotonic time at which the message stamped ``stamp`` (ns) is played."""
        return self.start + (stamp - self.first) / 1e9 / self.rate

    def bag_time(self, now: float) -> int:
        """The bag time (ns) played at monotonic time ``now``: what ``--clock`` says."""
        return self.first + round(max(now - self.start, 0.0) * self.rate * 1e9)


def clock_serialized(stamp: int) -> bytes:
    """A rosgraph_msgs/Clock of bag time ``stamp`` (ns), serialized."""
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(int(stamp), 1_000_000_000)
    return serialize_message(msg)
