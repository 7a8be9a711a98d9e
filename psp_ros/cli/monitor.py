"""``psp-ros monitor [BAG_DIR]``: watch a match in the browser, live or recorded.

Without BAG_DIR it joins the running match of this ROS domain (``--namespace``: the
match under NS) and follows it; with one it plays that recording, with play, pause,
speed and a time slider. Either way it serves the page on localhost and prints its
URL; Ctrl-C stops it. The match never notices: see psp_ros.monitor.live.
"""

from __future__ import annotations

import argparse
import asyncio
import errno
import signal
import sys

from psp_ros.args import given_path, positive_float
from psp_ros.cli.topic import add_namespace_option

DEFAULT_PORT = 8765


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("monitor", help="watch the running match (or a recorded one) in the "
                                       "browser")
    p.add_argument("bag", type=given_path, nargs="?", default=None, metavar="BAG_DIR",
                   help="play this recording (psp-ros bag record, launch --record) "
                        "instead of following the running match")
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"port of the page (default {DEFAULT_PORT}; 0: any free one)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default 127.0.0.1: this machine only)")
    p.add_argument("--fps", type=positive_float, default=30.0,
                   help="frames a second sent to each page (default 30)")
    p.add_argument("--sim-config", type=given_path, default=None,
                   help="simulator YAML whose pitch to draw (default config/sim.yaml)")
    add_namespace_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from psp_ros.cli.topic import match_namespace
    from psp_ros.monitor.server import MonitorServer
    from psp_ros.sim.config import load_sim_config

    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port must be in 0..65535, got {args.port}")
    pitch = load_sim_config(args.sim_config).pitch
    if args.bag is not None:
        from psp_ros.monitor.recording import NotARecording, NoWorldStates, RecordingFeed

        try:
            feed = RecordingFeed(args.bag)
        except NotARecording as exc:
            print(f"psp-ros monitor: error: {exc}", file=sys.stderr)
            return 1 if isinstance(exc, NoWorldStates) else 2  # nothing to show, or no bag
        what = f"the recording {args.bag} ({feed.cycles[0]}..{feed.cycles[-1]}, cycles)"
    else:
        from psp_ros.monitor.live import LiveFeed

        feed = LiveFeed(match_namespace(args))
        what = f"the match on {feed.topic} (ROS_DOMAIN_ID from the environment)"
    server = MonitorServer(feed, pitch, fps=args.fps)

    def ready(url: str) -> None:
        print(f"monitor: {url}  showing {what}; Ctrl-C to stop", flush=True)

    async def main() -> None:
        stop = asyncio.Event()
        loop = asyncio.get_running_loop()
        for s in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(s, stop.set)
        await server.serve(args.host, args.port, ready, stop)

    try:
        asyncio.run(main())
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            print(f"psp-ros monitor: error: port {args.port} is in use on {args.host}: give "
                  f"another with --port (0: any free one)", file=sys.stderr)
            return 2
        if exc.errno in (errno.EADDRNOTAVAIL, errno.EAFNOSUPPORT):
            print(f"psp-ros monitor: error: --host {args.host} is not an address of this "
                  f"machine", file=sys.stderr)
            return 2
        raise
    finally:
        feed.close()
    print("monitor: stopped", flush=True)
    return 0
