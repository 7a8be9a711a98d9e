"""``psp-ros daemon start|stop|status``, and the client side of the graph daemon.

Every graph verb used to join the graph afresh and wait for discovery to settle: seconds
per call beside a running match. ros2cli answers at once because a daemon keeps
discovery warm; so does psp_ros. The first ``topic list|info``, ``node list|info`` or
``param ...`` in a ROS graph starts ``psp_ros.cli.daemon_server`` in the background: one
hidden participant (``_psp_ros_daemon_<pid>``) that stays on the graph and runs those
verbs for the callers, over a Unix socket, with the discovery it has kept current. The
caller prints what the daemon wrote and exits with its code. The daemon ends by itself
after ``IDLE_S`` without a request (``PSP_ROS_DAEMON_IDLE`` seconds, or ``daemon start
--idle S``); ``--no-daemon`` (or ``PSP_ROS_NO_DAEMON=1``) is the direct path.

A graph is a ROS_DOMAIN_ID with its discovery settings (``ROS_AUTOMATIC_DISCOVERY_RANGE``,
``ROS_STATIC_PEERS``, the Fast DDS transports): each has a daemon of its own, its socket
``/tmp/psp_ros-<uid>/daemon-<domain>-<hash>.sock``. Nothing here imports rclpy, so a
call answered by the daemon costs a Python start-up and a socket round trip.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from psp_ros.args import positive_float

IDLE_ENV = "PSP_ROS_DAEMON_IDLE"
NO_DAEMON_ENV = "PSP_ROS_NO_DAEMON"
IDLE_S = 1800.0  # a daemon without a request for this long ends
START_S = 20.0  # a daemon being started answers its first ping within this (it settles)
REQUEST_S = 120.0  # a verb's answer: its own --timeout bounds it well inside this
# What decides which graph a process joins: a daemon per distinct set of these.
GRAPH_ENV = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS",
             "FASTDDS_BUILTIN_TRANSPORTS", "ROS_LOCALHOST_ONLY")
# The verbs the daemon runs (command, verb). echo, hz, team status and bag record read
# messages and subscribe themselves.
SERVED = {("topic", "list"), ("topic", "info"), ("node", "list"), ("node", "info"),
          ("param", "list"), ("param", "get"), ("param", "describe"), ("param", "dump"),
          ("param", "set")}


def runtime_dir() -> Path:
    """The folder of this user's daemon sockets, logs and locks (made private)."""
    path = Path(tempfile.gettempdir()) / f"psp_ros-{os.getuid()}"
    path.mkdir(mode=0o700, exist_ok=True)
    return path


def graph_key(env: Mapping[str, str] | None = None) -> str:
    """``<domain>-<hash>``: which graph a process with ``env`` joins."""
    env = os.environ if env is None else env
    text = "\n".join(f"{k}={env.get(k, '')}" for k in GRAPH_ENV)
    domain = env.get("ROS_DOMAIN_ID", "").strip() or "0"
    return f"{domain}-{hashlib.sha256(text.encode()).hexdigest()[:10]}"


def socket_path(env: Mapping[str, str] | None = None) -> Path:
    return runtime_dir() / f"daemon-{graph_key(env)}.sock"


def log_path(env: Mapping[str, str] | None = None) -> Path:
    return runtime_dir() / f"daemon-{graph_key(env)}.log"


def idle_seconds(env: Mapping[str, str] | None = None) -> float:
    """``PSP_ROS_DAEMON_IDLE`` (seconds > 0), else IDLE_S; ValueError for a bad value."""
    text = (os.environ if env is None else env).get(IDLE_ENV, "").strip()
    if not text:
        return IDLE_S
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value > 0:
        raise ValueError(f"{IDLE_ENV}={text!r}: expected seconds > 0 (e.g. 600)")
    return value


def request(payload: dict[str, Any], timeout: float,
            env: Mapping[str, str] | None = None) -> dict[str, Any] | None:
    """Send ``payload`` to this graph's daemon and return its answer; None when no
    daemon listens (or it went away before answering)."""
    path = socket_path(env)
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
        sock.settimeout(timeout)
        try:
            sock.connect(str(path))
            sock.sendall(json.dumps(payload).encode() + b"\n")
            chunks = []
            while True:
                chunk = sock.recv(65536)
                if not chunk:
                    break
                chunks.append(chunk)
        except (FileNotFoundError, ConnectionRefusedError, ConnectionResetError,
                BrokenPipeError, TimeoutError):
            return None
    try:
        answer = json.loads(b"".join(chunks) or b"null")
    except ValueError:
        return None
    return answer if isinstance(answer, dict) else None


def status(env: Mapping[str, str] | None = None, timeout: float = 2.0
           ) -> dict[str, Any] | None:
    """The running daemon's ping answer (pid, domain, uptime, idle, requests), or None."""
    return request({"op": "ping"}, timeout, env)


def start(idle: float | None = None, env: Mapping[str, str] | None = None,
          wait: float = START_S) -> dict[str, Any] | None:
    """This graph's daemon, started unless it runs; its ping answer, or None if it did
    not answer within ``wait`` s (its log says why)."""
    found = status(env)
    if found is not None:
        return found
    env = dict(os.environ if env is None else env)
    env.pop("PSP_ROS_PARENT_PID", None)  # it outlives whoever started it
    argv = [sys.executable, "-m", "psp_ros.cli.daemon_server",
            "--idle", str(idle if idle is not None else idle_seconds(env))]
    with log_path(env).open("ab") as log:
        subprocess.Popen(argv, env=env, stdin=subprocess.DEVNULL, stdout=log,
                         stderr=subprocess.STDOUT, start_new_session=True, close_fds=True)
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        found = request({"op": "ping"}, max(0.1, deadline - time.monotonic()), env)
        if found is not None:
            return found
        time.sleep(0.05)
    return None


def stop(env: Mapping[str, str] | None = None, wait: float = 15.0) -> int | None:
    """Stop this graph's daemon; its pid, or None if none ran. Waits (``wait`` s at
    most) until it has left the graph."""
    from psp_ros.launch.processes import pid_alive

    found = status(env)
    if found is None:
        return None
    request({"op": "stop"}, 5.0, env)
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline and pid_alive(found["pid"]):
        time.sleep(0.05)
    return int(found["pid"])


def served(args: argparse.Namespace) -> bool:
    """Whether the daemon runs this command for the caller (a served verb, and neither
    ``--no-daemon`` nor PSP_ROS_NO_DAEMON)."""
    if (args.command, getattr(args, "verb", None)) not in SERVED:
        return False
    if getattr(args, "no_daemon", False):
        return False
    return os.environ.get(NO_DAEMON_ENV, "").strip() not in ("1", "true", "yes")


def may_serve(argv: Sequence[str]) -> bool:
    """Whether ``psp-ros ARGV`` looks like a served verb (no help asked, no --no-daemon,
    no PSP_ROS_NO_DAEMON): then psp-ros's main parses it with the served verbs alone,
    without the full parser's imports (two seconds of numpy, numba and matplotlib)."""
    words = list(argv)
    if len(words) < 2 or (words[0], words[1]) not in SERVED:
        return False
    if any(w in ("-h", "--help", "--no-daemon") for w in words):
        return False
    return os.environ.get(NO_DAEMON_ENV, "").strip() not in ("1", "true", "yes")


def run_served(argv: Sequence[str]) -> int | None:
    """Run ``psp-ros ARGV`` in this graph's daemon (started if need be), print what it
    wrote, and return its exit code; None when no daemon could take it (the caller
    then answers itself)."""
    if start() is None:
        print(f"psp-ros: warning: the graph daemon did not start within {START_S:g} s "
              f"(its log: {log_path()}); answering without it", file=sys.stderr)
        return None
    answer = request({"op": "run", "argv": list(argv)}, REQUEST_S)
    if answer is None:  # it stopped (idle) between the ping and the request: once more
        answer = request({"op": "run", "argv": list(argv)}, REQUEST_S) if start() else None
    if answer is None:
        return None
    sys.stdout.write(answer.get("stdout", ""))
    sys.stdout.flush()
    sys.stderr.write(answer.get("stderr", ""))
    sys.stderr.flush()
    return int(answer.get("code", 1))


# --- the verbs ------------------------------------------------------------------------
def register(sub: argparse._SubParsersAction) -> None:
    d = sub.add_parser("daemon", help="the graph daemon that answers topic, node and param "
                                      "verbs at once (start, stop, status)")
    verbs = d.add_subparsers(dest="verb", required=True, metavar="{start,stop,status}")
    p = verbs.add_parser("start", help="start this ROS graph's daemon (if it is not running)")
    p.add_argument("--idle", type=positive_float, default=None, metavar="S",
                   help=f"end after S seconds without a request (default {IDLE_S:g}, or "
                        f"{IDLE_ENV})")
    p.set_defaults(func=daemon_start)
    p = verbs.add_parser("stop", help="stop this ROS graph's daemon")
    p.set_defaults(func=daemon_stop)
    p = verbs.add_parser("status", help="whether this ROS graph's daemon runs (exit 0) or "
                                        "not (exit 1)")
    p.set_defaults(func=daemon_status)


def _describe(found: dict[str, Any]) -> str:
    return (f"pid {found['pid']}, ROS_DOMAIN_ID {found['domain']}, up {found['uptime']:.0f} "
            f"s, idle {found['idle']:.0f} s of {found['idle_limit']:g}, "
            f"{found['requests']} requests, {found['nodes']} nodes on its graph")


def daemon_start(args: argparse.Namespace) -> int:
    running = status()
    if running is not None:
        print(f"the graph daemon is running already: {_describe(running)}")
        return 0
    found = start(args.idle)
    if found is None:
        print(f"psp-ros daemon start: error: the daemon did not answer within {START_S:g} s; "
              f"its log: {log_path()}", file=sys.stderr)
        return 1
    print(f"the graph daemon started: {_describe(found)}")
    return 0


def daemon_stop(args: argparse.Namespace) -> int:
    pid = stop()
    print("the graph daemon is not running" if pid is None
          else f"the graph daemon stopped (pid {pid})")
    return 0


def daemon_status(args: argparse.Namespace) -> int:
    found = status()
    if found is None:
        print("the graph daemon is not running (the next topic, node or param verb "
              "starts it)")
        return 1
    print(f"the graph daemon is running: {_describe(found)}")
    return 0
