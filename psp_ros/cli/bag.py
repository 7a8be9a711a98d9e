"""``psp-ros bag record|info|play|render``: rosbag2 files, without rosbag2.

``record`` with no topic records the match's topics (``psp_ros.ros.recorder``), which it
subscribes to at once, before the match has started; ``-a`` records every topic of the
graph as it appears, and named topics are recorded once they appear. ``--namespace NS``
records the match under NS (its topics, and relative topic names resolve in NS). The bag is a new
rosbag2 folder (MCAP by default) that ``ros2 bag``, Foxglove and ``rosbags`` read. It
stops on Ctrl-C, SIGTERM or ``--duration`` seconds after its first message (``--wait``
bounds the wait for that), and always closes the bag. ``play`` (psp_ros.cli.bag_play)
publishes a bag on the graph; ``render`` (psp_ros.cli.bag_render) draws it as a video.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from psp_ros.args import positive_float
from psp_ros.cli import bag_play, bag_render
from psp_ros.cli.topic import add_namespace_option
from psp_ros.ros.bagfile import BagError, open_bag

STORAGES = ("mcap", "sqlite3")  # (here, not from the recorder: no rclpy for --help)
_DISCOVERY_S = 0.5  # -a and named topics: look for new topics this often
_STARTUP_REPORT_S = 0.1  # before kick-off: say what of cycle 0 has come this often
# At the stop, what arrived is written until nothing has come for DRAIN_QUIET_S (the
# launcher gives a recorder 5 s after SIGINT before SIGTERM).
DRAIN_QUIET_S = 0.3
DRAIN_MAX_S = 3.0


def register(sub: argparse._SubParsersAction) -> None:
    b = sub.add_parser("bag", help="record topics to a rosbag2 file (MCAP), or describe one")
    verbs = b.add_subparsers(dest="verb", required=True,
                             metavar="{record,info,play,render}")
    p = verbs.add_parser("record", help="record topics of the live graph to a new bag")
    p.add_argument("topics", nargs="*", metavar="TOPIC",
                   help="topics to record, once they appear (default: the match's "
                        "topics, from before it starts)")
    p.add_argument("-a", "--all", action="store_true",
                   help="record every topic of the graph, as it appears")
    p.add_argument("-o", "--output", default=None,
                   help="the bag's folder, which must not exist yet (default: "
                        "rosbag2_YYYY_MM_DD-HH_MM_SS here)")
    p.add_argument("-s", "--storage", choices=STORAGES, default="mcap",
                   help="storage format (default mcap, as rosbag2 on Kilted)")
    p.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="stop S seconds after the first message (default: at Ctrl-C or "
                        "SIGTERM); a recorder started beside a busy match can take "
                        "seconds to be matched, and that wait is not recorded")
    p.add_argument("--wait", type=positive_float, default=30.0, metavar="S",
                   help="with --duration: stop if no message has come after S seconds "
                        "(default 30)")
    p.add_argument("--sim-time", action="store_true",
                   help="stamp world states and commands with their cycle's simulated "
                        "time (0.1 s a cycle), the rest with the newest world state's, "
                        "instead of the time they came: a lockstep match then plays "
                        "back at match speed")
    p.add_argument("--drain", action="store_true",
                   help="after the stop, go on writing what the readers still hold until "
                        "nothing has come for 0.3 s (3 s at most): for a recorder stopped "
                        "after the nodes it records, as launch --record does (beside a "
                        "running match it would record up to 3 s more)")
    add_namespace_option(p)
    p.set_defaults(func=bag_record)
    p = verbs.add_parser("info", help="topics, types, message counts and time span of a bag")
    p.add_argument("bag", help="a rosbag2 folder")
    p.set_defaults(func=bag_info)
    p = verbs.add_parser("play", help="publish a recorded match on the graph, each topic "
                                      "with its recorded QoS and timing")
    bag_play.add_arguments(p)
    p.set_defaults(func=bag_play.main)
    p = verbs.add_parser("render", help="draw a recording's world states as a video "
                                        "(MP4 or GIF), the picture of match --replay")
    bag_render.add_arguments(p)
    p.set_defaults(func=bag_render.main)


def _output(args: argparse.Namespace) -> Path | str:
    """The new bag's folder, or what is wrong with it."""
    path = Path(args.output) if args.output is not None else \
        Path(time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S"))
    if path.exists():
        return (f"{path} already exists: give another -o (a bag is never written over "
                f"or added to)")
    if path.parent.exists() and not path.parent.is_dir():
        return f"{str(path.parent)!r} is a file, not a folder to write {path.name} in"
    if not path.parent.is_dir():
        return f"no folder {str(path.parent)!r} to write {path.name} in (create it first)"
    return path


def drain(g: Any, recorder: Any, hurry: Any) -> None:
    """Take what has arrived but is not written yet: spin until nothing has come for
    DRAIN_QUIET_S, DRAIN_MAX_S at most (or a second signal). Under load a recorder runs
    behind what its readers hold: stopped at once, one lost a player's last 160 cycles of
    commands that the players had sent, and the recorder's readers had acknowledged."""
    from psp_ros.ros.runtime import spin_until

    deadline = time.monotonic() + DRAIN_MAX_S
    while not hurry.done() and time.monotonic() < deadline:
        if time.monotonic() - recorder.last_message_at >= DRAIN_QUIET_S:
            return
        spin_until(g.executor, hurry, DRAIN_QUIET_S / 3)


class Discovery:
    """A timer callback: start recording each topic of the graph (``wanted`` only,
    unless None) that the recorder lacks, once it has a publisher other than the
    recorder itself, with a QoS that matches them all. A topic whose type is not
    installed or has no definition is named once and left out."""

    def __init__(self, g: Any, recorder: Any, wanted: set[str] | None) -> None:
        self.g, self.recorder, self.wanted = g, recorder, wanted
        self.skipped: set[str] = set()

    def __call__(self) -> None:
        from psp_ros.cli.topic import _fq
        from psp_ros.ros.qos import matching_qos

        node = self.g.node
        mine = node.get_fully_qualified_name()
        for name, types in self.g.topic_types().items():
            if name in self.recorder.counts or name in self.skipped \
                    or (self.wanted is not None and name not in self.wanted):
                continue
            pubs = [p for p in node.get_publishers_info_by_topic(name) if _fq(p) != mine]
            if not pubs:
                continue  # only subscribers so far, or only our own report
            try:
                self.recorder.add(name, types[0], matching_qos(pubs))
            except ValueError as exc:  # not installed, or no definition
                self.skipped.add(name)
                print(f"psp-ros bag record: warning: not recording {name}: {exc}",
                      file=sys.stderr, flush=True)


def bag_record(args: argparse.Namespace) -> int:
    from rclpy.task import Future
    from std_msgs.msg import String

    from psp_ros.cli.topic import graph, graph_advice, match_namespace, resolve_topic
    from psp_ros.ros import qos, topics
    from psp_ros.ros.recorder import Recorder, match_topics, startup_text
    from psp_ros.ros.runtime import die_with_parent

    if args.all and args.topics:
        print("psp-ros bag record: error: give topics or -a, not both", file=sys.stderr)
        return 2
    path = _output(args)
    if isinstance(path, str):
        print(f"psp-ros bag record: error: {path}", file=sys.stderr)
        return 2
    ns = match_namespace(args)
    wanted = {resolve_topic(t, args.namespace) for t in args.topics}
    known = {name: (kind, profile) for name, kind, profile in match_topics(ns)}
    stop: Future = Future()
    hurry: Future = Future()  # a second signal: close now, backlog or not
    begun: Future = Future()  # the first message came, or a signal: --duration counts

    def on_signal(signum: int, _frame: Any) -> None:
        # End the spin; the bag is closed after it (and after the backlog), never
        # in the middle of a write.
        if not begun.done():
            begun.set_result(signum)
        for future in (stop, hurry):
            if not future.done():
                future.set_result(signum)
                break

    def on_first_message() -> None:
        if not begun.done():
            begun.set_result(0)

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    die_with_parent()  # a launcher's recorder: SIGTERM when the launcher dies
    try:
        with graph(0.0, node_name=topics.recorder_node(os.getpid()), namespace=ns) as g:
            recorder = Recorder(g.node, path, args.storage, args.sim_time,
                                on_first_message=on_first_message, namespace=ns)
            try:
                # The match's own topics at once (their types and QoS are known):
                # discovery would match them seconds into a match.
                for name in sorted(known if args.all or not wanted else wanted & known.keys()):
                    recorder.add(name, *known[name])
                if not args.all and not wanted:
                    what = f"the match's {len(known)} topics"
                else:
                    what = "every topic as it appears" if args.all else \
                        f"{', '.join(sorted(wanted))} as they appear"
                    discover = Discovery(g, recorder, None if args.all else wanted)
                    discover()
                    g.node.create_timer(_DISCOVERY_S, discover)
                report = g.node.create_publisher(String, topics.RECORDER_STARTUP,
                                                 qos.CONTROL_QOS)

                def say_startup() -> None:
                    text = recorder.startup_report()
                    if text is not None:
                        report.publish(String(data=startup_text(g.node.get_name(), text)))

                g.node.create_timer(_STARTUP_REPORT_S, say_startup)
                until = f" for {args.duration:g} s from the first message (waiting up " \
                        f"to {args.wait:g} s for it)" if args.duration else " (Ctrl-C to stop)"
                print(f"recording {what} to {path}{until}", flush=True)
                if args.duration is None:
                    g.spin_until(stop, None)
                elif g.spin_until(begun, args.wait) and not stop.done():
                    g.spin_until(stop, args.duration)
                if args.drain:
                    drain(g, recorder, hurry)
            finally:
                recorder.close()
            print(recorder.summary(), flush=True)
            never = sorted(wanted - recorder.counts.keys())
            if never:
                print(f"psp-ros bag record: warning: never on the graph, not recorded: "
                      f"{', '.join(never)} (psp-ros topic list shows what is there)",
                      file=sys.stderr)
            if not any(c.messages for c in recorder.counts.values()):
                print(f"psp-ros bag record: error: no message was recorded (the bag is "
                      f"empty). {graph_advice()}", file=sys.stderr)
                return 1  # nothing found
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    return 0


def _when(ns: int) -> str:
    """A bag time: seconds, and the UTC date when it is a time of receipt (not the
    simulated time that --sim-time stamps, which starts at 0)."""
    text = f"{ns / 1e9:.3f} s"
    if ns > 10**18:  # after 2001: a wall-clock time
        text += time.strftime(" (%Y-%m-%d %H:%M:%S UTC)", time.gmtime(ns / 1e9))
    return text


def bag_info(args: argparse.Namespace) -> int:
    path = Path(args.bag)
    try:
        reader = open_bag(path)
    except BagError as exc:
        print(f"psp-ros bag info: error: {exc}", file=sys.stderr)
        return 2
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    try:
        files = sorted(p.name for p in path.iterdir() if p.name != "metadata.yaml")
        size = sum(p.stat().st_size for p in path.iterdir())
        print(f"Files:      {', '.join(files)}")
        print(f"Bag size:   {size / 2**20:.1f} MiB")
        print(f"Storage id: {info.get('storage_identifier', '?')}")
        if reader.message_count:
            print(f"Duration:   {reader.duration / 1e9:.3f} s")
            print(f"Start:      {_when(reader.start_time)}")
            print(f"End:        {_when(reader.end_time)}")
        print(f"Messages:   {reader.message_count}")
        print("Topics:")
        for conn in sorted(reader.connections, key=lambda c: c.topic):
            print(f"  {conn.topic} [{conn.msgtype}]: {conn.msgcount}")
    finally:
        reader.close()
    return 0
