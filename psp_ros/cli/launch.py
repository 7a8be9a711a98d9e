"""``psp-ros launch MATCH.yaml`` and ``psp-ros swap-opponent NAME``: the distributed match.

The verbs only: their arguments, and what they print and exit with. The launcher
itself (the match file, the node processes, its monitor node, the end-of-match report)
is the psp_ros.launch package.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
import time

from psp_ros.args import given_path
from psp_ros.cli.topic import add_namespace_option, namespace_type
from psp_ros.config import ConfigError
from psp_ros.launch.config import (
    check_config,
    check_run_dir,
    default_run_dir,
    load_match_config,
    unknown_team_text,
)
from psp_ros.launch.supervisor import Launcher
from psp_ros.ros.transport import use_default_transport


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start a distributed match (referee, players, opponent)",
                       description="Start the referee, the player nodes and the opponent as "
                                   "child processes, show a live status line, and print the "
                                   "summary when the match is over.")
    p.add_argument("config", type=given_path, nargs="?", default=None,
                   help="match YAML (default: config/match.yaml)")
    p.add_argument("--players-per-process", type=int, choices=(1, 11), default=None,
                   help="1: a process per player; 11: all players in one process")
    p.add_argument("--run-dir", type=given_path, default=None,
                   help="folder for logs and parameters (default: runs/<timestamp>/)")
    p.add_argument("--seed", type=int, default=None, help="override the match seed")
    p.add_argument("--max-cycles", type=int, default=None, help="override max_cycles")
    p.add_argument("--home", default=None,
                   help="override the home team (e.g. psp: the learning team)")
    p.add_argument("--away", default=None, help="override the opponent team")
    p.add_argument("--nodes", type=node_parts, default=None, metavar="PARTS",
                   help="start only these parts of the match, comma-separated: referee, "
                        "players, opponent (default: all); run the others elsewhere with "
                        "the same match file (docs/ros.md, Several hosts)")
    p.add_argument("--namespace", type=namespace_type, default=None, metavar="NS",
                   help="run the match under ROS namespace NS (default: the match YAML's "
                        "namespace, /psp): a second match under another namespace shares "
                        "the ROS domain without hearing this one")
    p.add_argument("--quiet", action="store_true", help="no live status line")
    p.add_argument("--json", action="store_true",
                   help="end with the summary as one JSON line (the record psp-ros match "
                        "--json gives, without the list of goals; the full record is "
                        "RUN_DIR/summary.json)")
    p.add_argument("--record", action=argparse.BooleanOptionalAction, default=None,
                   help="record the match's topics to RUN_DIR/bag (rosbag2, MCAP) from "
                        "cycle 0; --no-record: not, whatever the match YAML's record says")
    p.set_defaults(func=run_launch)

    s = sub.add_parser("swap-opponent", help="replace the running opponent node",
                       description="Ask the running launcher to stop the opponent node and "
                                   "start NAME in its place; the match goes on.")
    s.add_argument("name", help="team of the new opponent (e.g. opp_b), or external: your "
                                "own opponent node (examples/opponent_node.py)")
    s.add_argument("--timeout", type=float, default=10.0,
                   help="seconds to wait for the launcher to be found and to answer, in "
                        "all (default 10)")
    add_namespace_option(s)
    s.set_defaults(func=run_swap)


def node_parts(text: str) -> tuple[str, ...]:
    """``referee,opponent`` as the launch config's ``nodes``."""
    from psp_ros.launch.config import NODE_PARTS

    parts = tuple(p.strip() for p in text.split(",") if p.strip())
    unknown = [p for p in parts if p not in NODE_PARTS]
    if unknown or not parts:
        raise argparse.ArgumentTypeError(
            f"expected some of {', '.join(NODE_PARTS)} (comma-separated), got {text!r}")
    return parts


def run_launch(args: argparse.Namespace) -> int:
    from psp_ros.config import config_dir

    path = args.config if args.config is not None else config_dir() / "match.yaml"
    if not path.exists() and not path.is_absolute() and (config_dir() / path).is_file():
        path = config_dir() / path  # demo.yaml is config/demo.yaml, as pools and specs
    cfg = load_match_config(path, players_per_process=args.players_per_process,
                            seed=args.seed, max_cycles=args.max_cycles, home=args.home,
                            away=args.away, record=args.record,
                            nodes=args.nodes, namespace=args.namespace)
    try:
        check_config(cfg)
    except ConfigError as exc:  # the pool, policy or learner settings the file names
        raise ConfigError(f"{path}: {exc}") from None
    if args.run_dir is not None:
        check_run_dir(args.run_dir)
    launcher = Launcher(cfg, args.run_dir or default_run_dir(),
                        status_stream=None if args.quiet else sys.stderr,
                        json_line=args.json)
    code, _ = launcher.run()
    return code


def run_swap(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.task import Future
    from std_msgs.msg import String

    from psp_ros.cli.topic import match_namespace, matches_text, node_names
    from psp_ros.ros import qos, topics
    from psp_ros.ros.runtime import make_executor, spin_until

    if not math.isfinite(args.timeout) or args.timeout <= 0:
        raise ValueError("--timeout must be > 0")
    from psp_ros.launch.config import away_teams

    if args.name not in away_teams():  # the launcher checks too; say it without waiting
        raise ValueError(unknown_team_text(args.name, away=True))
    ns = match_namespace(args)
    use_default_transport(namespace=ns)
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = make_executor(context=context)
    try:
        node = rclpy.create_node(f"_psp_swap_{os.getpid()}", namespace=ns, context=context)
        executor.add_node(node)
        answer: Future = Future()
        ready: Future = Future()
        sub = node.create_subscription(
            String, topics.SWAP_RESULT, lambda m: answer.done() or answer.set_result(m.data),
            qos.CONTROL_QOS)
        pub = node.create_publisher(String, topics.SWAP_REQUEST, qos.CONTROL_QOS)

        def check() -> None:
            # Both directions matched, so neither the request nor the answer is lost.
            matched = pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0
            if matched and not ready.done():
                ready.set_result(True)

        node.create_timer(0.05, check)
        deadline = time.monotonic() + args.timeout
        if not spin_until(executor, ready, args.timeout):
            from psp_ros.cli.topic import graph_advice

            print("psp-ros swap-opponent: error: no launcher found on "
                  f"{topics.qualified(topics.SWAP_REQUEST, ns)} within {args.timeout:g} s."
                  f"{matches_text(node_names(node), ns)} {graph_advice()}",
                  file=sys.stderr)
            return 1
        pub.publish(String(data=args.name))
        if not spin_until(executor, answer, max(0.1, deadline - time.monotonic())):
            print("psp-ros swap-opponent: error: the launcher did not answer within "
                  f"{args.timeout} s", file=sys.stderr)
            return 1
        result = answer.result()
        if result.startswith("error: "):
            print(f"psp-ros swap-opponent: {result}", file=sys.stderr)
            return 2
        print(result)
        return 0 if result.startswith("ok") else 1
    finally:
        with contextlib.suppress(Exception):
            executor.shutdown()
        rclpy.try_shutdown(context=context)
