"""``psp-ros topic list|info|echo|hz`` and ``psp-ros node list``: the live graph, no ros2cli.

Each call joins the graph (the environment's ROS_DOMAIN_ID) with a hidden node
(``_psp_ros_cli_<pid>``), lets discovery run for ``--spin-time`` seconds, then
answers. ``echo`` and ``hz`` work for any topic whose message type is installed;
``echo`` prints YAML the way ``ros2 topic echo`` does, a ``---`` after each message.
Every wait is bounded: ``--timeout`` for the first message, ``--duration`` for ``hz``.
An ``echo`` type that the graph shows the topic without (``topic echo /psp/world_state
std_msgs/msg/String``) is refused as soon as the topic is seen, exit 2: no message would
ever arrive.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import difflib
import os
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

from psp_ros.args import nonneg_float, positive_int

DEFAULT_SPIN_TIME = 1.0
# A list is given once discovery has changed nothing for _SETTLE_QUIET_S. One second
# was too short beside a running match on 2 cores: about 1 list in 7 lacked a node or a
# topic whose participant answered late. Past _SETTLE_LIMIT_S the list is given with a
# warning.
_SETTLE_QUIET_S = 2.0
_SETTLE_STEP_S = 0.25
_SETTLE_LIMIT_S = 8.0
_NODE_INFO_QUIET_S = 1.0
_ANNOUNCE_WAIT_S = 1.0  # echo/hz: a wait for a topic longer than this is announced
# In the graph daemon, whose discovery is current: how long a node not (yet) on its
# graph is waited for, and how long a node's endpoints must stay the same for node info.
WARM_FIND_S = 0.5
WARM_QUIET_S = 0.2


def register(sub: argparse._SubParsersAction) -> None:
    t = sub.add_parser("topic", help="inspect topics of the live graph (list, info, echo, hz)")
    verbs = t.add_subparsers(dest="verb", required=True, metavar="{list,info,echo,hz}")

    def common(p: argparse.ArgumentParser, listing: bool = False, served: bool = True
               ) -> None:
        p.add_argument("--spin-time", type=nonneg_float, default=DEFAULT_SPIN_TIME,
                       help="seconds of discovery before answering (default 1; list, "
                            "info and node list then wait until the graph is stable)")
        add_namespace_option(p, listing)
        if served:
            add_no_daemon_option(p)

    p = verbs.add_parser("list", help="topics of the live graph (-t: with their types)")
    p.add_argument("-t", "--show-types", action="store_true", help="show each topic's type")
    common(p, listing=True)
    p.set_defaults(func=topic_list)

    p = verbs.add_parser("info", help="type, publishers and subscriptions of a topic")
    p.add_argument("topic")
    p.add_argument("-v", "--verbose", action="store_true", help="every endpoint and its QoS")
    common(p)
    p.set_defaults(func=topic_info)

    p = verbs.add_parser("echo", help="print messages of a topic as YAML")
    p.add_argument("topic")
    p.add_argument("type", nargs="?", default=None,
                   help="message type (pkg/msg/Type); default: the type on the graph "
                        "(a type the graph shows the topic without is refused)")
    p.add_argument("--once", action="store_true", help="print one message and exit")
    p.add_argument("-n", "--count", type=positive_int, default=None,
                   help="print N messages and exit")
    p.add_argument("--timeout", type=nonneg_float, default=None,
                   help="give up (exit 1) when no message arrived within S seconds")
    p.add_argument("--no-arr", action="store_true", help="do not print array contents")
    common(p, served=False)
    p.set_defaults(func=topic_echo)

    p = verbs.add_parser("hz", help="the rate at which a topic is published")
    p.add_argument("topic")
    p.add_argument("-w", "--window", type=positive_int, default=10000,
                   help="compute over the last N messages (default 10000)")
    p.add_argument("--duration", type=nonneg_float, default=None,
                   help="stop S seconds after the first message (default: until Ctrl-C)")
    p.add_argument("--timeout", type=nonneg_float, default=None,
                   help="give up (exit 1) when the topic has not appeared, or no message "
                        "arrived, within S seconds")
    common(p, served=False)
    p.set_defaults(func=topic_hz)

    n = sub.add_parser("node", help="inspect nodes of the live graph")
    nverbs = n.add_subparsers(dest="verb", required=True, metavar="{list,info}")
    p = nverbs.add_parser("list", help="fully qualified names of the running nodes")
    p.add_argument("-a", "--all", action="store_true", help="include hidden nodes (_name)")
    common(p, listing=True)
    p.set_defaults(func=node_list)
    p = nverbs.add_parser("info", help="a node's subscriptions, publishers and services")
    p.add_argument("node", help="its name: /psp/referee, or referee (the match's; "
                                "--namespace NS: NS/referee)")
    p.add_argument("--timeout", type=nonneg_float, default=10.0, action=TimeoutGiven,
                   help="wait at most S seconds for discovery to find the node (default 10)")
    common(p)
    p.set_defaults(func=node_info)


def namespace_type(text: str) -> str:
    """argparse type of ``--namespace``: ``m2`` is ``/m2``; a name ROS refuses, refused."""
    from psp_ros.ros.topics import check_namespace

    try:
        return check_namespace(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_namespace_option(p: argparse.ArgumentParser, listing: bool = False) -> None:
    """``--namespace NS`` of a graph verb: the match it is about (``listing``: what a
    list shows)."""
    from psp_ros.ros.topics import NAMESPACE

    p.add_argument("--namespace", type=namespace_type, default=None, metavar="NS",
                   help="show only what is under namespace NS (a match's, e.g. /m2)"
                   if listing else f"the match's namespace (default {NAMESPACE}; "
                                   f"psp-ros launch --namespace): names without a leading "
                                   f"/ are looked up in it")


# The longest a graph verb runs beyond its --spin-time and --timeout (docs/ros.md,
# Inspector): the graph daemon started (or this process's middleware), discovery
# settling, and the bounded teardown.
VERB_MARGIN_S = 20.0 + _SETTLE_LIMIT_S + 5.0


def verb_bound(argv: tuple[str, ...] | list[str]) -> float:
    """The documented bound of ``psp-ros ARGV`` (a graph verb): --spin-time + --timeout
    (node info and param: 10 s unless given; the others wait for nothing) +
    VERB_MARGIN_S."""
    words = list(argv)

    def value(flag: str, default: float) -> float:
        return float(words[words.index(flag) + 1]) if flag in words else default

    waits = tuple(words[:2]) in {("node", "info")} or words[:1] == ["param"]
    return (value("--spin-time", DEFAULT_SPIN_TIME) + value("--timeout", 10.0 if waits else 0.0)
            + VERB_MARGIN_S)


class TimeoutGiven(argparse.Action):
    """``--timeout S`` that also records that it was given (``timeout_given``): the graph
    daemon answers "no such node" after WARM_FIND_S unless the user asked to wait."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        setattr(namespace, self.dest, values)
        namespace.timeout_given = True


def add_no_daemon_option(p: argparse.ArgumentParser) -> None:
    """``--no-daemon`` of a verb the graph daemon answers (psp_ros.cli.daemon)."""
    p.add_argument("--no-daemon", action="store_true",
                   help="join the graph from this process instead of asking the graph "
                        "daemon (slower: discovery starts from scratch)")


def match_namespace(args: argparse.Namespace) -> str:
    """The namespace of the match a verb is about: ``--namespace``, else ``/psp``."""
    from psp_ros.ros.topics import NAMESPACE

    return getattr(args, "namespace", None) or NAMESPACE


def matches_on_graph(running: list[str]) -> list[str]:
    """The namespaces in which a match's referee runs, among the nodes ``running``."""
    from psp_ros.ros.topics import REFEREE_NODE

    return sorted({fq.rpartition("/")[0] or "/" for fq in running
                   if fq.rpartition("/")[2] == REFEREE_NODE})


def matches_text(running: list[str], namespace: str) -> str:
    """`` Matches on the graph: /m2 (pick one with --namespace).`` when the match
    ``namespace`` is not among those on the graph but others are; else empty."""
    found = matches_on_graph(running)
    if not found or namespace in found:
        return ""
    return (f" No match runs under {namespace}; matches on the graph: {', '.join(found)} "
            f"(pick one with --namespace).")


def graph_advice(needs: str = "a match is running (psp-ros launch)") -> str:
    """The next step when nothing answered on the graph: where the match should be.

    ``psp-ros team status`` and ``psp-ros swap-opponent`` end their "nothing found"
    errors with it; ``needs`` says what should be running.
    """
    from psp_ros.ros.transport import domain_shown

    return (f"Check that {needs}, in this ROS_DOMAIN_ID ({domain_shown()}), with the same "
            f"ROS_AUTOMATIC_DISCOVERY_RANGE; `psp-ros topic list` shows what is on the graph.")


class GraphError(Exception):
    """A node or a parameter that is not on the graph: the message (exit 1)."""


def node_names(node: Any) -> list[str]:
    """Fully qualified names of the nodes on the graph (as rclpy ``node`` sees it), but
    ``node``'s own."""
    names = {f"{ns.rstrip('/')}/{name}" for name, ns in node.get_node_names_and_namespaces()}
    names.discard(node.get_fully_qualified_name())
    return sorted(names)


def is_hidden(fq: str) -> bool:
    """A hidden node (its name starts with ``_``: the command-line tools' own)."""
    return fq.rsplit("/", 1)[-1].startswith("_")


def resolve_node(name: str, running: list[str], namespace: str | None = None) -> str:
    """The fully qualified name of node ``name`` among ``running``; GraphError if none.

    A name without ``/`` is ``NAMESPACE/NAME`` when a ``namespace`` is given; else
    ``/NAME`` if that runs, else the default match's ``/psp/NAME`` (``referee``)."""
    from psp_ros.ros.topics import NAMESPACE, qualified

    if name.startswith("/"):
        candidates = [name]
    elif namespace is not None:
        candidates = [qualified(name, namespace)]
    else:
        candidates = [f"/{name}", qualified(name, NAMESPACE)]
    for fq in candidates:
        if fq in running:
            return fq
    close = difflib.get_close_matches(candidates[-1], running, n=3, cutoff=0.6)
    hint = f" Did you mean {' or '.join(close)}?" if close else ""
    shown = ", ".join(n for n in running if not is_hidden(n))
    asked = candidates[-1].rpartition("/")[0] or "/"
    raise GraphError(f"no node {candidates[-1]} on the graph.{hint} Running: "
                     f"{shown or 'none'}.{matches_text(running, asked)} " + graph_advice())


def find_node(g: Graph, name: str, timeout: float, namespace: str | None = None,
              patient: bool = False) -> str:
    """Node ``name``'s fully qualified name once discovery has found it (``timeout`` s at
    most; then GraphError, naming the nodes that were found); ``namespace``: as
    ``resolve_node``'s. On the daemon's warm graph a node not there is waited for
    WARM_FIND_S only, unless ``patient`` (an explicit --timeout: a node just started
    may take its discovery's seconds to appear)."""
    quick = g.warm and not patient
    deadline = time.monotonic() + (min(timeout, WARM_FIND_S) if quick else timeout)
    while True:
        try:
            return resolve_node(name, node_names(g.node), namespace)
        except GraphError:
            if time.monotonic() >= deadline:
                raise
        g.spin(0.1)


# --- a short-lived graph participant ------------------------------------------------------
class Graph:
    """A hidden node and an executor on a context of its own; ``spin(s)`` is bounded.

    ``warm``: the graph daemon's, whose discovery has run all along; a verb then answers
    from what it knows instead of waiting for discovery to find more.
    """

    def __init__(self, node: Any, executor: Any, warm: bool = False) -> None:
        self.node = node
        self.executor = executor
        self.warm = warm
        self._param_clients: dict[str, Any] = {}

    def param_client(self, node: str) -> Any:
        """An rclpy AsyncParameterClient of ``node``; the daemon keeps them (their
        service endpoints stay matched, so the next request is answered at once)."""
        from rclpy.parameter_client import AsyncParameterClient

        client = self._param_clients.get(node)
        if client is None:
            client = AsyncParameterClient(self.node, node)
            if self.warm:
                self._param_clients[node] = client
        return client

    def spin(self, seconds: float) -> None:
        from rclpy.task import Future

        from psp_ros.ros.runtime import spin_until

        spin_until(self.executor, Future(), seconds)

    def settle(self, quiet: float = _SETTLE_QUIET_S, limit: float = _SETTLE_LIMIT_S,
               step: float = _SETTLE_STEP_S,
               signature: Callable[[], object] | None = None) -> bool:
        """Spin on while discovery still changes the graph (endpoints, nodes; or what
        ``signature`` gives), for at most ``limit`` s; True once it stayed the same for
        ``quiet`` s.

        Without the ros2 daemon every call starts discovery from scratch, and a graph
        of 14 nodes takes a few seconds to be known in full on a busy machine.
        """
        look = signature or self._signature
        deadline = time.monotonic() + limit
        last = look()
        stable_since = time.monotonic()
        while time.monotonic() - stable_since < quiet:
            if time.monotonic() >= deadline:
                return False
            self.spin(step)
            now = look()
            if now != last:
                last, stable_since = now, time.monotonic()
        return True

    def _signature(self) -> tuple:
        node = self.node
        topics = sorted((name, tuple(types)) for name, types in node.get_topic_names_and_types())
        counts = tuple((name, node.count_publishers(name), node.count_subscribers(name))
                       for name, _ in topics)
        return tuple(topics), counts, tuple(sorted(node.get_node_names_and_namespaces()))

    def spin_until(self, future: Any, seconds: float | None) -> bool:
        from psp_ros.ros.runtime import spin_until

        return spin_until(self.executor, future, seconds)

    def topic_types(self) -> dict[str, list[str]]:
        return dict(self.node.get_topic_names_and_types())

    def wait_for_topic(self, topic: str, timeout: float | None,
                       verb: str = "") -> list[str] | None:
        """The topic's types once it is on the graph, or None after ``timeout`` s.

        With ``verb`` (``echo``, ``hz``), a wait longer than a second is announced on
        stderr once, so a misspelt name does not look like a silent hang.
        """
        if verb and (timeout is None or timeout > _ANNOUNCE_WAIT_S):
            types = self.wait_for_topic(topic, _ANNOUNCE_WAIT_S)
            if types:
                return types
            until = "" if timeout is None else f" for up to {timeout:g} s"
            print(f"psp-ros topic {verb}: waiting{until} for {topic} to appear on the graph "
                  f"(psp-ros topic list shows what is there; Ctrl-C to stop)",
                  file=sys.stderr, flush=True)
            timeout = None if timeout is None else timeout - _ANNOUNCE_WAIT_S
        from rclpy.task import Future

        found: Future = Future()

        def check() -> None:
            types = self.topic_types().get(topic)
            if types and not found.done():
                found.set_result(types)

        check()
        timer = self.node.create_timer(0.05, check)
        try:
            self.spin_until(found, timeout)
        finally:
            self.node.destroy_timer(timer)
        return found.result() if found.done() else None


# The graph daemon's own participant, while it runs a verb (psp_ros.cli.daemon_server):
# ``graph()`` then yields it, warm, instead of joining the graph afresh.
_shared: Graph | None = None
# Teardowns of graphs a verb has left, run by ``close_graphs`` once its exit code is
# known (``defer_teardown``), so that a teardown that hangs ends the process with it.
_pending: list[Callable[[], None]] | None = None
GRAPH_TEARDOWN_S = 5.0  # a verb's teardown of its participant takes this long at most


def share_graph(g: Graph | None) -> None:
    """Make ``graph()`` yield ``g`` (the daemon's warm participant); None: stop."""
    global _shared
    _shared = g


def defer_teardown() -> None:
    """From now on ``graph()`` leaves its teardown to ``close_graphs`` (psp-ros's main)."""
    global _pending
    if _pending is None:
        _pending = []


def close_graphs(code: int) -> None:
    r"""Tear down the graphs the verb used, each bounded by GRAPH_TEARDOWN_S: a
    middleware teardown that hangs (seen once in a few hundred ``param get``\ s, after
    the answer was printed) ends the process with the verb's ``code`` instead of holding
    it until someone kills it."""
    global _pending
    from psp_ros.ros.runtime import teardown_guard

    pending, _pending = _pending or [], None
    if not pending:
        return
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    for close in reversed(pending):
        with teardown_guard("psp-ros", lambda: code, GRAPH_TEARDOWN_S):
            close()


@contextlib.contextmanager
def graph(spin_time: float, settle: str = "", node_name: str = "",
          namespace: str = "/") -> Iterator[Graph]:
    """A graph participant (a hidden node, ``node_name`` or ``_psp_ros_cli_<pid>``, in
    ``namespace``: a match's, for a verb that names its topics relative to it) for
    ``spin_time`` s of discovery; with ``settle`` (the command's words, for its
    warning) until the graph stops changing. In the graph daemon: its own participant,
    whose discovery is current already."""
    if _shared is not None and not node_name and namespace == "/":
        yield _shared
        return
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from psp_ros.ros.runtime import make_executor
    from psp_ros.ros.transport import use_default_transport

    use_default_transport(namespace=namespace)
    context = rclpy.Context()
    # No rclpy signal handlers: Ctrl-C raises KeyboardInterrupt (psp-ros reports it).
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context=context)
    node = rclpy.create_node(node_name or f"_psp_ros_cli_{os.getpid()}", context=context,
                             namespace=namespace, start_parameter_services=False)
    executor.add_node(node)
    g = Graph(node, executor)
    try:
        g.spin(spin_time)
        if settle and not g.settle():
            print(f"psp-ros {settle}: warning: discovery was still finding nodes or "
                  f"topics after {_SETTLE_LIMIT_S:g} s: what follows may be incomplete "
                  f"(run the command again)", file=sys.stderr, flush=True)
        yield g
    finally:
        def close() -> None:
            with contextlib.suppress(Exception):
                executor.shutdown()
            with contextlib.suppress(Exception):
                node.destroy_node()
            rclpy.try_shutdown(context=context)

        if _pending is None:
            close()
        else:
            _pending.append(close)


def resolve_topic(topic: str, namespace: str | None = None) -> str:
    """``topic`` as a full name: a relative one under ``namespace`` (``--namespace``;
    without one, under ``/``, as ros2cli does); ValueError for one ROS would never carry
    (rcl's rule: a wait for it would never end)."""
    from rclpy.exceptions import InvalidTopicNameException
    from rclpy.validate_full_topic_name import validate_full_topic_name

    from psp_ros.ros.topics import qualified

    full = qualified(topic, namespace or "/")
    try:
        validate_full_topic_name(full)
    except InvalidTopicNameException as exc:
        why = str(exc).splitlines()[0].removeprefix("Invalid topic name: ").rstrip(":")
        raise ValueError(f"{topic!r} is not a topic name: {why}") from None
    return full


# --- verbs ----------------------------------------------------------------------------------
def under(name: str, namespace: str | None) -> bool:
    """Whether graph name ``name`` is inside ``namespace`` (None: any)."""
    return namespace is None or name.startswith(namespace.rstrip("/") + "/")


def topic_list(args: argparse.Namespace) -> int:
    with graph(args.spin_time, settle="topic list") as g:
        for name, types in sorted(g.topic_types().items()):
            if not under(name, args.namespace):
                continue
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _qos_text(qos: Any) -> str:
    text = f"reliability {qos.reliability.name.lower()}, durability {qos.durability.name.lower()}"
    if qos.history.name.lower() != "unknown":
        text += f", history {qos.history.name.lower()} depth {qos.depth}"
    else:  # DDS discovery does not carry them (ros2 topic info -v says UNKNOWN too)
        text += ", history and depth not announced (docs/ros.md, Topics)"
    return text


def topic_info(args: argparse.Namespace) -> int:
    topic = resolve_topic(args.topic, args.namespace)
    with graph(args.spin_time, settle="topic info") as g:
        types = g.topic_types().get(topic)
        if not types:
            print(f"psp-ros topic info: unknown topic {topic}", file=sys.stderr)
            return 1
        pubs = g.node.get_publishers_info_by_topic(topic)
        subs = [s for s in g.node.get_subscriptions_info_by_topic(topic)
                if s.node_name != g.node.get_name()]
        print(f"Type: {', '.join(types)}")
        print(f"Publisher count: {len(pubs)}")
        if args.verbose:
            for info in pubs:
                print(f"  {_fq(info)}: {_qos_text(info.qos_profile)}")
        print(f"Subscription count: {len(subs)}")
        if args.verbose:
            for info in subs:
                print(f"  {_fq(info)}: {_qos_text(info.qos_profile)}")
    return 0


def _fq(info: Any) -> str:
    ns = info.node_namespace.rstrip("/")
    return f"{ns}/{info.node_name}"


def _subscriber_qos(g: Graph, topic: str) -> Any:
    """Compatible with every publisher: best effort if one is, transient local if all are."""
    from psp_ros.ros.qos import matching_qos

    return matching_qos(g.node.get_publishers_info_by_topic(topic))


def topic_echo(args: argparse.Namespace) -> int:
    from rclpy.task import Future

    from psp_ros.ros.introspect import full_type_name, import_message_type, message_to_yaml

    topic = resolve_topic(args.topic, args.namespace)
    limit = 1 if args.once else args.count
    wanted = None if args.type is None else full_type_name(args.type)
    msg_type = None if args.type is None else import_message_type(args.type)
    with graph(args.spin_time) as g:
        # Wait for the topic even when its type is given: the subscription's QoS follows
        # the publishers seen (a latched topic needs transient local), and a type the
        # graph contradicts would never deliver.
        types = g.wait_for_topic(topic, args.timeout, verb="echo")
        if not types:
            print(f"psp-ros topic echo: topic {topic} not found"
                  + (f" within {args.timeout} s" if args.timeout is not None else ""),
                  file=sys.stderr)
            return 1
        if wanted is not None and wanted not in types:
            return _wrong_type("echo", topic, sorted(types), wanted)
        if msg_type is None:
            msg_type = import_message_type(types[0])
        done: Future = Future()
        first: Future = Future()
        printed = [0]

        def on_msg(msg: Any) -> None:
            if done.done():
                return
            if not _write(message_to_yaml(msg, args.no_arr) + "---\n", done):
                return
            printed[0] += 1
            if not first.done():
                first.set_result(True)
            if limit is not None and printed[0] >= limit:
                done.set_result(True)

        g.node.create_subscription(msg_type, topic, on_msg, _subscriber_qos(g, topic))
        if args.timeout is not None and not g.spin_until(first, args.timeout):
            print(f"psp-ros topic echo: no message on {topic} within {args.timeout} s",
                  file=sys.stderr)
            return 1
        g.spin_until(done, None)
    return _reader_gone_check(done)


def _write(text: str, stop: Any) -> bool:
    """Print ``text`` at once; when the reader has gone (``| head``), end the command
    through ``stop`` instead: raised inside an rclpy callback, the BrokenPipeError would
    be logged by the executor as a FATAL error with its stack."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        if not stop.done():
            stop.set_result(_READER_GONE)
        return False
    return True


_READER_GONE = "reader gone"


def _reader_gone_check(stop: Any) -> int:
    """0; or, when ``_write`` found the reader gone, the BrokenPipeError that ``psp-ros``
    answers quietly (outside the callback now)."""
    if stop.done() and stop.result() == _READER_GONE:
        raise BrokenPipeError
    return 0


def _wrong_type(verb: str, topic: str, types: list[str], wanted: str | None) -> int:
    print(f"psp-ros topic {verb}: error: {topic} has type {', '.join(types)}, not {wanted} "
          f"(leave the type out to use the graph's)", file=sys.stderr)
    return 2


def hz_report(stamps: collections.deque[float]) -> str | None:
    """``ros2 topic hz``'s report of the arrival times in ``stamps`` (None if < 2)."""
    if len(stamps) < 2:
        return None
    gaps = [b - a for a, b in zip(stamps, list(stamps)[1:], strict=False)]
    mean = statistics.fmean(gaps)
    rate = 1.0 / mean if mean > 0 else float("inf")
    std = statistics.pstdev(gaps)
    return (f"average rate: {rate:.3f}\n\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s "
            f"std dev: {std:.5f}s window: {len(stamps)}")


class HzWindow:
    """The arrival times ``topic hz`` reports on, once a second.

    A report with no message since the last one says "no new messages", as rostopic
    did: repeating the last average would show a paused or finished match (or a dead
    publisher) as a topic still running at full rate.
    """

    def __init__(self, window: int) -> None:
        self.stamps: collections.deque[float] = collections.deque(maxlen=window + 1)
        self._fresh = False  # a message came since the last report

    def arrived(self, t: float) -> None:
        self.stamps.append(t)
        self._fresh = True

    def report(self) -> str:
        text = hz_report(self.stamps) if self._fresh else None
        self._fresh = False
        return text if text else "no new messages"


def topic_hz(args: argparse.Namespace) -> int:
    from rclpy.task import Future

    from psp_ros.ros.introspect import import_message_type

    topic = resolve_topic(args.topic, args.namespace)
    with graph(args.spin_time) as g:
        types = g.wait_for_topic(topic, args.timeout, verb="hz")
        if not types:
            print(f"psp-ros topic hz: topic {topic} not found", file=sys.stderr)
            return 1
        window = HzWindow(args.window)
        first = Future()

        def on_msg(_data: bytes) -> None:
            window.arrived(time.monotonic())
            if not first.done():
                first.set_result(True)

        # raw=True: count messages without paying for deserialising them.
        g.node.create_subscription(import_message_type(types[0]), topic, on_msg,
                                   _subscriber_qos(g, topic), raw=True)
        # The window starts at the first message: matching a new subscription can take
        # seconds on a loaded machine, and that is not the topic's rate.
        if not g.spin_until(first, args.timeout):
            print(f"psp-ros topic hz: no message on {topic} within {args.timeout} s",
                  file=sys.stderr)
            return 1

        stop: Future = Future()
        g.node.create_timer(1.0, lambda: _write(window.report() + "\n", stop))
        g.spin_until(stop, args.duration)
    return _reader_gone_check(stop)


def node_list(args: argparse.Namespace) -> int:
    with graph(args.spin_time, settle="node list") as g:
        for fq in node_names(g.node):
            if (args.all or not is_hidden(fq)) and under(fq, args.namespace):
                print(fq)
    return 0


def node_info(args: argparse.Namespace) -> int:
    """``ros2 node info``'s sections: each endpoint's name and type, sorted."""
    with graph(args.spin_time) as g:
        deadline = time.monotonic() + args.timeout
        try:
            fq = find_node(g, args.node, args.timeout, args.namespace,
                           getattr(args, "timeout_given", False))
        except GraphError as exc:
            print(f"psp-ros node info: error: {exc}", file=sys.stderr)
            return 1
        ns, _, name = fq.rpartition("/")
        ns = ns or "/"
        # The endpoints come with the node's discovery data, after its name and one by
        # one on a loaded machine: answer once they have not changed for a second
        # (within --timeout).
        g.settle(WARM_QUIET_S if g.warm else _NODE_INFO_QUIET_S,
                 max(0.0, deadline - time.monotonic()),
                 signature=lambda: _node_endpoints(g, name, ns))
        print(fq)
        for title, endpoints in _node_endpoints(g, name, ns):
            print(f"  {title}:")
            for topic, types in endpoints:
                print(f"    {topic}: {', '.join(types)}")
    return 0


def _node_endpoints(g: Graph, name: str, ns: str) -> list[tuple[str, list]]:
    node = g.node
    return [(title, sorted((t, list(types)) for t, types in get(name, ns)))
            for title, get in (("Subscribers", node.get_subscriber_names_and_types_by_node),
                               ("Publishers", node.get_publisher_names_and_types_by_node),
                               ("Service Servers", node.get_service_names_and_types_by_node),
                               ("Service Clients", node.get_client_names_and_types_by_node))]
