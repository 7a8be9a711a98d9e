"""``psp-ros bag play BAG_DIR``: publish a recorded match on the graph, as ``ros2 bag play``.

Each topic is published with its recorded writers' QoS (the bag's
``offered_qos_profiles``) and its messages as the CDR bytes that were recorded (nothing
is deserialised), each at its recorded time from the first one, ``--rate`` times as
fast. Where it plays: the shell's ``ROS_DOMAIN_ID``, and the recorded match namespace
unless ``--namespace NS`` moves it (psp_ros.ros.playback). A world state is never played
where a match's referee already publishes one: the bag would race that match.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

from psp_ros.args import nonneg_float, positive_float
from psp_ros.cli.topic import namespace_type

ACK_WAIT_S = 5.0  # at the end, how long the readers get to acknowledge the last messages
_GUARD_POLL_S = 0.05
_NAME_WAIT_S = 2.0  # a rival publisher seen: how long its node's name is waited for


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", metavar="BAG_DIR", help="a rosbag2 folder (bag record, launch --record)")
    p.add_argument("--rate", type=positive_float, default=1.0, metavar="R",
                   help="play R times as fast as recorded (default 1)")
    p.add_argument("--loop", action="store_true",
                   help="play the bag again from its start when it ends, until Ctrl-C")
    p.add_argument("--topics", nargs="+", metavar="TOPIC", default=None,
                   help="play only these topics of the bag: names as recorded "
                        "(/psp/world_state) or relative to its match namespace "
                        "(world_state); put BAG_DIR before them")
    p.add_argument("--clock", action="store_true",
                   help="publish the bag's time as it plays on the clock topic (40 Hz; "
                        "/clock, or NS/clock with --namespace NS other than /psp), for "
                        "use_sim_time nodes, instead of the recorded clock")
    p.add_argument("--namespace", type=namespace_type, default=None, metavar="NS",
                   help="play the match under NS instead of its recorded namespace "
                        "(the prefix of its world_state topic): /psp/... is played as "
                        "NS/...; the domain is the shell's (ROS_DOMAIN_ID=N psp-ros bag play)")
    p.add_argument("--wait-for-readers", type=nonneg_float, default=0.0, metavar="S",
                   help="before the first message, wait up to S seconds until every "
                        "played topic has a reader (default 0: play at once)")


class Topic:
    """One played topic: the bag's connections of it, where it goes, its publisher."""

    def __init__(self, name: str, target: str, msgtype: str, conns: list[Any]) -> None:
        self.name, self.target, self.msgtype, self.conns = name, target, msgtype, conns
        self.publisher: Any = None

    @property
    def messages(self) -> int:
        return sum(c.msgcount for c in self.conns)


def _fail(text: str, code: int) -> int:
    print(f"psp-ros bag play: error: {text}", file=sys.stderr)
    return code


def _plan(reader: Any, args: argparse.Namespace) -> tuple[dict[str, Topic], str | None] | int:
    """The topics to play (by recorded name) and the bag's match namespace, or the exit
    code of a one-line error."""
    from psp_ros.ros import topics
    from psp_ros.ros.playback import match_namespace, renamed, select_topics

    source = match_namespace(reader.connections)
    if args.namespace is not None and source is None:
        return _fail(f"{args.bag} has no world state of a match, so no match namespace "
                     f"for --namespace to move: play it without --namespace (into another "
                     f"domain: ROS_DOMAIN_ID=N psp-ros bag play)", 2)
    recorded = sorted({c.topic for c in reader.connections})
    names = recorded
    if args.topics is not None:
        names, unknown = select_topics(recorded, args.topics, source)
        if unknown:
            shown = ", ".join(recorded[:8]) + (", ..." if len(recorded) > 8 else "")
            return _fail(f"no topic {', '.join(unknown)} in {args.bag} (it has {shown}; "
                         f"psp-ros bag info {args.bag} lists them all)", 2)
    if args.clock:  # the bag's time replaces the recorded clock
        names = [n for n in names if n != topics.clock_topic(source or topics.NAMESPACE)]
    played: dict[str, Topic] = {}
    for name in names:
        conns = [c for c in reader.connections if c.topic == name]
        played[name] = Topic(name, renamed(name, source, args.namespace), conns[0].msgtype,
                             conns)
    return played, source


def _rival(node: Any, topic: str, stop: threading.Event) -> str | None:
    """Who else publishes ``topic`` (a world state) within the launcher's discovery
    time, or None: ``node`` has no publisher of it yet. A publisher is seen before its
    node's name is: the name is waited for a moment."""
    from psp_ros.launch.monitor import DISCOVERY_S

    deadline = time.monotonic() + DISCOVERY_S
    seen_at: float | None = None
    while not stop.is_set():
        now = time.monotonic()
        infos = node.get_publishers_info_by_topic(topic)
        if infos:
            seen_at = now if seen_at is None else seen_at
            names = sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos
                            if not i.node_name.startswith("_NODE_NAME_UNKNOWN")})
            if names or now - seen_at >= _NAME_WAIT_S:
                return ", ".join(names) or "a node whose name is not known yet"
        elif now >= deadline:
            return None
        stop.wait(_GUARD_POLL_S)
    return None


def main(args: argparse.Namespace) -> int:
    from psp_ros.cli.bag import BagError, open_bag

    try:
        reader = open_bag(Path(args.bag))
    except BagError as exc:
        return _fail(str(exc), 2)
    try:
        return _play(reader, args)
    finally:
        reader.close()


def _play(reader: Any, args: argparse.Namespace) -> int:
    from psp_ros.cli.topic import graph
    from psp_ros.ros import qos, topics
    from psp_ros.ros.introspect import import_message_type
    from psp_ros.ros.playback import WORLD_STATE_TYPE
    from psp_ros.ros.transport import domain_shown

    plan = _plan(reader, args)
    if isinstance(plan, int):
        return plan
    played, source = plan
    total = sum(t.messages for t in played.values())
    if not total:  # (rosbags reads every topic when given none)
        return _fail(f"nothing to play: {args.bag} holds no message"
                     + (" of those topics" if args.topics else "")
                     + (" besides its clock, which --clock replaces" if args.clock else ""), 1)
    target_ns = args.namespace or source or topics.NAMESPACE
    stop = threading.Event()
    interrupted: list[int] = []

    def on_signal(signum: int, _frame: Any) -> None:
        interrupted.append(signum)
        stop.set()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with graph(0.0, node_name=f"_psp_ros_bag_play_{os.getpid()}",
                   namespace=target_ns) as g:
            node = g.node
            for t in played.values():
                if t.msgtype == WORLD_STATE_TYPE:
                    rival = _rival(node, t.target, stop)
                    if rival is not None:
                        return _fail(
                            f"a match's referee already publishes {t.target} in "
                            f"ROS_DOMAIN_ID {domain_shown()} ({rival}): play the bag "
                            f"into another namespace (--namespace /replay) or domain "
                            f"(ROS_DOMAIN_ID=N psp-ros bag play), or stop that match", 1)
            for name, t in list(played.items()):
                try:
                    cls = import_message_type(t.msgtype)
                except ValueError as exc:
                    print(f"psp-ros bag play: warning: not playing {name}: {exc}",
                          file=sys.stderr, flush=True)
                    del played[name]
                    continue
                from psp_ros.ros.playback import playback_qos

                t.publisher = node.create_publisher(
                    cls, t.target, playback_qos(o for c in t.conns
                                                for o in c.ext.offered_qos_profiles))
            clock = node.create_publisher(
                import_message_type("rosgraph_msgs/msg/Clock"),
                topics.clock_topic(target_ns), qos.CLOCK_QOS) if args.clock else None
            print(_what(args, played, source, target_ns, clock), flush=True)
            if args.wait_for_readers:
                _wait_for_readers(played, args.wait_for_readers, stop)
            sent, passes = _run(reader, args, played, clock, stop)
            deadline = time.monotonic() + ACK_WAIT_S
            for t in played.values():  # the last messages reach their readers
                left = deadline - time.monotonic()
                if left > 0 and t.publisher.get_subscription_count():
                    t.publisher.wait_for_all_acked(_duration(left))
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    loops = f" in {passes} passes" if passes > 1 else ""
    if interrupted:
        print(f"stopped after {sent} messages{loops}", flush=True)
        return 0 if args.loop else 130
    print(f"played {sent} messages{loops}", flush=True)
    return 0


def _duration(seconds: float) -> Any:
    from rclpy.duration import Duration

    return Duration(nanoseconds=int(seconds * 1e9))


def _what(args: argparse.Namespace, played: dict[str, Topic], source: str | None,
          target_ns: str, clock: Any) -> str:
    """The line that says what is played where."""
    from psp_ros.ros.transport import domain_shown

    total = sum(t.messages for t in played.values())
    where = f"ROS_DOMAIN_ID {domain_shown()}"
    if source is None:
        where += " (no world state in this bag: every topic under its recorded name)"
    elif args.namespace is not None and args.namespace != source:
        where += f", the match of {source} under {target_ns}"
    else:
        where += f", under {source}"
    extras = [f"rate {args.rate:g}"] + (["looping"] if args.loop else []) \
        + ([f"the bag's time on {clock.topic_name}"] if clock is not None else [])
    n = len(played)
    return (f"playing {total} messages on {n} topic{'' if n == 1 else 's'} of {args.bag} into "
            f"{where} ({', '.join(extras)}; Ctrl-C to stop)")


def _wait_for_readers(played: dict[str, Topic], seconds: float,
                      stop: threading.Event) -> None:
    deadline = time.monotonic() + seconds
    while not stop.is_set():
        lonely = [t.target for t in played.values() if not t.publisher.get_subscription_count()]
        if not lonely:
            return
        if time.monotonic() >= deadline:
            shown = ", ".join(lonely[:5]) + (", ..." if len(lonely) > 5 else "")
            print(f"psp-ros bag play: note: no reader after {seconds:g} s on {shown}; "
                  f"playing all the same", file=sys.stderr, flush=True)
            return
        stop.wait(_GUARD_POLL_S)


def _run(reader: Any, args: argparse.Namespace, played: dict[str, Topic], clock: Any,
         stop: threading.Event) -> tuple[int, int]:
    """Play the bag (again and again with --loop) until its end or ``stop``: (messages
    sent, passes begun)."""
    from psp_ros.ros.playback import CLOCK_PERIOD_S, Pace, clock_serialized

    by_id = {c.id: t for t in played.values() for c in t.conns}
    conns = [c for t in played.values() for c in t.conns]
    sent = passes = 0
    while not stop.is_set():
        passes += 1
        pace: Pace | None = None
        next_tick = time.monotonic()
        for conn, stamp, raw in reader.messages(connections=conns):
            if pace is None:
                pace = Pace(stamp, time.monotonic(), args.rate)
            due = pace.due(stamp)
            while not stop.is_set():
                now = time.monotonic()
                if clock is not None and now >= next_tick:
                    clock.publish(clock_serialized(pace.bag_time(now)))
                    next_tick = now + CLOCK_PERIOD_S
                if now >= due:
                    break
                stop.wait(min(due, next_tick) - now if clock is not None else due - now)
            if stop.is_set():
                break
            by_id[conn.id].publisher.publish(raw if isinstance(raw, bytes) else bytes(raw))
            sent += 1
        if not args.loop or pace is None:
            break
    return sent, passes
