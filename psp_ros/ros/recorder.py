"""Recording topics of the live graph to a rosbag2, the way ``ros2 bag record`` does.

rosbag2 is not installable here (no ros2cli); the ``rosbags`` library writes the same
format (MCAP by default, as rosbag2 on Kilted; or SQLite 3), which ``ros2 bag``,
Foxglove and ``rosbags`` itself read. Messages are written as the CDR bytes that came
in (raw subscriptions: nothing is deserialised), each topic with its type's definition
and RIHS01 hash, worked out from the installed interface files (``<prefix>/share/PKG/
msg/*.msg``) on top of Kilted's standard interfaces, so a reader needs no psp_ros.

Timestamps are the time of receipt (``ros2 bag record``'s), or with ``sim_time`` the
simulated time of the message's own cycle (world states, commands) or of the newest
world state (the rest): 0.1 s a cycle, so a lockstep match recorded at hundreds of
cycles a second plays back at match speed.

Before kick-off the recorder says what of cycle 0 it holds (``startup_report``, sent as
``startup_text`` on RECORDER_STARTUP); a referee with ``wait_for_recorder`` reads it
with ``parse_startup`` and kicks off once it covers ``startup_needs``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from psp_ros.ros import qos, topics
from psp_ros.ros.codec import (
    player_command_from_serialized,
    team_command_from_serialized,
    world_state_from_serialized,
)
from psp_ros.sim.state import UNUMS

STARTUP_WORLD_STATE, STARTUP_OPPONENT = "world_state", "opponent"  # startup_report's words
# A recorder's own queue: it must not drop what it has been sent while it writes.
READER_DEPTH = 1000


def recording_qos(profile: QoSProfile) -> QoSProfile:
    """``profile`` (a topic's QoS) with a reader queue deep enough for a recorder."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=READER_DEPTH,
                      reliability=profile.reliability, durability=profile.durability)


def match_topics(namespace: str = topics.NAMESPACE) -> list[tuple[str, str, QoSProfile]]:
    """(topic, type, its writers' QoS) of every topic the match in ``namespace``
    publishes (``psp_ros.ros.topics``), by full name: known in advance, so they are
    subscribed before the match starts and the recording has its first cycle."""
    out = [(topics.WORLD_STATE, "psp_ros_msgs/msg/WorldState", qos.WORLD_STATE_PUB_QOS),
           (topics.clock_topic(namespace), "rosgraph_msgs/msg/Clock", qos.CLOCK_QOS),
           (topics.RIGHT_COMMAND, "psp_ros_msgs/msg/TeamCommand", qos.COMMAND_PUB_QOS),
           (topics.DIAGNOSTICS, "diagnostic_msgs/msg/DiagnosticArray", qos.DIAGNOSTICS_QOS),
           (topics.MARKERS, "visualization_msgs/msg/MarkerArray", qos.MARKERS_QOS),
           (topics.SWAP_REQUEST, "std_msgs/msg/String", qos.CONTROL_QOS),
           (topics.SWAP_RESULT, "std_msgs/msg/String", qos.CONTROL_QOS)]
    for unum in UNUMS:
        out.append((topics.player_command(unum), "psp_ros_msgs/msg/PlayerCommand",
                    qos.COMMAND_PUB_QOS))
        out.append((topics.player_status(unum), "psp_ros_msgs/msg/PlanStatus",
                    qos.STATUS_QOS))
    return [(topics.qualified(name, namespace), kind, profile) for name, kind, profile in out]


def offered_qos(profile: QoSProfile) -> Any:
    """A writer's ``profile`` in a bag's metadata (``offered_qos_profiles``): what
    ``ros2 bag play`` publishes the topic with, so a latched topic is replayed latched.
    Deadline, lifespan and lease 0 are the defaults (none)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    none = QosTime(0, 0)
    reliable = profile.reliability == ReliabilityPolicy.RELIABLE
    latched = profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    return Qos(QosHistory.KEEP_LAST, profile.depth,
               QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
               QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE,
               none, none, QosLiveliness.AUTOMATIC, none, False)


def startup_needs(unums: Iterable[int], opponent: bool) -> set[str]:
    """What a recorder must hold of cycle 0 for a match of these players (and an
    opponent): the words of ``Recorder.startup_report``."""
    return {STARTUP_WORLD_STATE, *(str(u) for u in unums),
            *((STARTUP_OPPONENT,) if opponent else ())}


def startup_text(node_name: str, report: str) -> str:
    """A RECORDER_STARTUP message: who says it (a referee waits for one recorder), then
    the report."""
    return f"{node_name} {report}".strip()


def parse_startup(text: str) -> tuple[str, set[str]]:
    """(recorder node name, what it holds) of a RECORDER_STARTUP message."""
    name, *has = text.split() or [""]
    return name, set(has)


def interface_dirs() -> list[Path]:
    """Where installed interface packages keep their definitions: ``share/`` of every
    AMENT_PREFIX_PATH entry, and of this Python's prefix (the ros-* wheels')."""
    import os

    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [Path(p) / "share" for p in prefixes]


def typestore_for(msgtypes: Iterable[str]) -> Any:
    """Kilted's standard interfaces, plus every installed package ``msgtypes`` name
    that the store does not know (all of its .msg files, so nested types resolve)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_KILTED)
    register_packages(store, msgtypes)
    return store


def register_packages(store: Any, msgtypes: Iterable[str]) -> None:
    """Add to ``store`` the installed packages of the ``msgtypes`` it does not know."""
    from rosbags.typesys import get_types_from_msg

    wanted = {t.split("/")[0] for t in msgtypes if t not in store.fielddefs}
    for pkg in sorted(wanted):
        for share in interface_dirs():
            files = sorted((share / pkg / "msg").glob("*.msg"))
            if files:
                types: dict[str, Any] = {}
                for f in files:
                    types.update(get_types_from_msg(f.read_text(), f"{pkg}/msg/{f.stem}"))
                store.register(types)
                break


class UnknownType(ValueError):
    """A topic's type has no definition this recorder can find (a type that is not
    installed at all is a plain ValueError, from import_message_type)."""


@dataclass
class TopicCount:
    msgtype: str
    messages: int = 0


@dataclass
class Recorder:
    """Raw subscriptions on ``node`` written to a new bag at ``path``."""

    node: Any
    path: Path
    storage: str = "mcap"
    sim_time: bool = False
    counts: dict[str, TopicCount] = field(default_factory=dict)
    #: Called once, when the first message has been written (``bag record --duration``
    #: counts from then).
    on_first_message: Callable[[], None] | None = None
    #: The namespace of the match recorded (its topics are known by their full names).
    namespace: str = topics.NAMESPACE

    def __post_init__(self) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[self.storage]
        self._writer = Writer(self.path, version=9, storage_plugin=plugin)
        self._writer.open()
        self._store = typestore_for(t for _, t, _ in match_topics(self.namespace))
        ns = self.namespace
        self._world_state = topics.qualified(topics.WORLD_STATE, ns)
        self._right_command = topics.qualified(topics.RIGHT_COMMAND, ns)
        # The command topics of the left team's players, and their unums.
        self._command_unums = {topics.qualified(topics.player_command(u), ns): u
                               for u in UNUMS}
        self._stamp_ns = 0
        self.last_message_at = time.monotonic()  # (of the last message written)
        self.cycles: set[int] = set()
        self.bad_world_states = 0
        self._subs: list[Any] = []
        # Which of cycle 0's lockstep messages have come (startup_report), until a
        # world state past cycle 0 does: then the match is on.
        self._startup: set[str] | None = set()
        self.command_cycles: dict[str, set[int]] = {}
        # --sim-time: messages without a cycle of their own that come before the first
        # world state wait for it (stamped 0, they would open the bag long before it).
        self._held: list[tuple[Any, str, bytes]] | None = [] if self.sim_time else None

    def add(self, topic: str, msgtype: str, profile: QoSProfile) -> None:
        """Record ``topic`` (type ``pkg/msg/Name``) from now on; ``profile`` is its
        writers' QoS, which the bag keeps and the reader follows, with a deep queue."""
        from psp_ros.ros.introspect import full_type_name, import_message_type

        msgtype = full_type_name(msgtype)
        cls = import_message_type(msgtype)  # ValueError when not installed: before the bag
        register_packages(self._store, [msgtype])  # a package outside the known ones
        if msgtype not in self._store.fielddefs:
            raise UnknownType(f"no definition of {msgtype} found under "
                              f"{', '.join(str(d) for d in interface_dirs())}")
        conn = self._writer.add_connection(topic, msgtype, typestore=self._store,
                                           serialization_format="cdr",
                                           offered_qos_profiles=[offered_qos(profile)])
        self.counts[topic] = TopicCount(msgtype)
        self._subs.append(self.node.create_subscription(
            cls, topic, partial(self._on_message, conn, topic),
            recording_qos(profile), raw=True))

    def _on_message(self, conn: Any, topic: str, data: bytes) -> None:
        cycle = self._cycle_of(topic, data)
        if topic == self._world_state and cycle is not None:
            self.cycles.add(cycle)
            self._stamp_ns = cycle * 100_000_000
            if self._startup is not None:
                if cycle == 0:
                    self._startup.add(STARTUP_WORLD_STATE)
                else:
                    self._startup = None
            if self._held is not None:  # --sim-time: what came before, at this time
                held, self._held = self._held, None
                for c, t, d in held:
                    self._write(c, t, self._stamp_ns, d)
        elif cycle is not None and self._startup is not None and cycle == 0:
            unum = self._command_unums.get(topic)
            self._startup.add(STARTUP_OPPONENT if unum is None else str(unum))
        if not self.sim_time:
            self._write(conn, topic, time.time_ns(), data)
        elif cycle is not None:  # a lockstep message: its own cycle's simulated time
            self._write(conn, topic, cycle * 100_000_000, data)
        elif self._held is not None:
            self._held.append((conn, topic, data))
        else:
            self._write(conn, topic, self._stamp_ns, data)

    def _write(self, conn: Any, topic: str, stamp: int, data: bytes) -> None:
        self._writer.write(conn, stamp, data)
        self.counts[topic].messages += 1
        self.last_message_at = time.monotonic()
        if self.on_first_message is not None:
            first, self.on_first_message = self.on_first_message, None
            first()

    def _cycle_of(self, topic: str, data: bytes) -> int | None:
        """The cycle a world state or command is of (None: another topic, or bytes that
        do not decode, which are recorded all the same: they were on the wire). The
        cycles of the commands are kept, to say at the end which are missing."""
        try:
            if topic == self._world_state:
                return world_state_from_serialized(data).cycle
            if topic == self._right_command:
                cycle = team_command_from_serialized(data)[0]
            elif topic in self._command_unums:
                cycle = player_command_from_serialized(data)[0]
            else:
                return None
        except ValueError:
            if topic == self._world_state:
                self.bad_world_states += 1
            return None
        self.command_cycles.setdefault(topic, set()).add(cycle)
        return cycle

    def startup_report(self) -> str | None:
        """What of cycle 0 has come, for RECORDER_STARTUP: ``world_state``, ``opponent``
        and the unums whose command arrived, space-separated; None once the match is on
        (a world state past cycle 0 came)."""
        if self._startup is None:
            return None
        return " ".join(sorted(self._startup))

    def missing_cycles(self) -> int:
        """Cycles between the first and last world state recorded that none came for."""
        if not self.cycles:
            return 0
        return max(self.cycles) - min(self.cycles) + 1 - len(self.cycles)

    def close(self) -> None:
        for sub in self._subs:
            self.node.destroy_subscription(sub)
        self._subs.clear()
        for conn, topic, data in self._held or ():  # no world state ever came
            self._write(conn, topic, 0, data)
        self._held = None
        self._writer.close()

    def summary(self) -> str:
        """What was recorded, a line per topic that had messages, and what is missing."""
        total = sum(c.messages for c in self.counts.values())
        lines = [f"bag: {self.path} ({self.storage}), {total} messages"]
        for topic, c in sorted(self.counts.items()):
            if c.messages:
                lines.append(f"  {topic} [{c.msgtype}]: {c.messages}")
        if self.cycles:
            lo, hi = min(self.cycles), max(self.cycles)
            missing = self.missing_cycles()
            lines.append(f"  world states of cycles {lo}..{hi}"
                         + (f": {missing} cycles missing (the recorder fell behind)"
                            if missing else ", none missing"))
        if self.command_cycles:
            firsts = {min(c) for c in self.command_cycles.values()}
            # A command answers a world state: every cycle from a topic's first to the
            # one before the last world state's should be there (a reader cut off from
            # a node's writers shows as a topic that ends early).
            last = max(self.cycles) - 1 if self.cycles else -1
            gaps = {t: max(*c, last) - min(c) + 1 - len(c)
                    for t, c in self.command_cycles.items()}
            start = f"from cycle {min(firsts)}" if len(firsts) == 1 else \
                f"from cycles {min(firsts)}-{max(firsts)}"
            lost = sum(gaps.values())
            lines.append(f"  commands on {len(self.command_cycles)} topics, {start}"
                         + (f": {lost} missing on {sum(1 for g in gaps.values() if g)} topics"
                            if lost else ", none missing"))
        return "\n".join(lines)
