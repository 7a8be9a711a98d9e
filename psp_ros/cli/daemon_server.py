"""The graph daemon itself: ``python -m psp_ros.cli.daemon_server --idle S``.

Started by ``psp_ros.cli.daemon.start`` (the first served verb in a graph, or ``psp-ros
daemon start``), in a session of its own so that it outlives its caller. One hidden node
(``_psp_ros_daemon_<pid>``) joins the graph and stays: Fast DDS keeps its view of the
graph current in its own threads, so between requests the daemon only waits on its
socket. A request is one JSON line, answered with one JSON line:

- ``{"op": "ping"}``: pid, domain, uptime, idle seconds, requests served, nodes seen;
- ``{"op": "run", "argv": [...]}``: ``psp-ros ARGV`` run here, on the warm graph
  (``psp_ros.cli.topic.share_graph``), its stdout, stderr and exit code;
- ``{"op": "stop"}``: leave the graph and exit.

Requests are served one at a time, in arrival order. Only one daemon runs per graph: a
second one started at the same moment finds the lock taken and exits. The daemon ends
after ``--idle`` seconds without a request, on SIGTERM or SIGINT, and removes its socket.
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import io
import json
import os
import select
import signal
import socket
import sys
import time
import traceback
from typing import Any

from psp_ros.cli import daemon

_READ_S = 5.0  # a client that connected sends its request within this
_MAX_PARAM_CLIENTS = 64  # nodes whose parameter clients the daemon keeps matched


class Daemon:
    def __init__(self, idle: float) -> None:
        self.idle = idle
        self.started = time.monotonic()
        self.last_request = self.started
        self.requests = 0
        self.stopping = False
        self.graph: Any = None

    def ping(self) -> dict[str, Any]:
        from psp_ros.cli.topic import node_names
        from psp_ros.ros.transport import domain_shown

        now = time.monotonic()
        return {"pid": os.getpid(), "domain": domain_shown(), "uptime": now - self.started,
                "idle": now - self.last_request, "idle_limit": self.idle,
                "requests": self.requests, "nodes": len(node_names(self.graph.node))}

    def run(self, argv: list[str]) -> dict[str, Any]:
        from psp_ros.cli.main import main

        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse: the caller parsed the same argv first
                code = exc.code if isinstance(exc.code, int) else 2
            except Exception:
                traceback.print_exc()
                code = 1
        self._trim_param_clients()
        return {"code": code, "stdout": out.getvalue(), "stderr": err.getvalue()}

    def _trim_param_clients(self) -> None:
        """Forget the parameter clients of nodes beyond the newest few (a daemon that
        outlives many matches would otherwise keep six clients per node it was asked)."""
        kept = self.graph._param_clients
        while len(kept) > _MAX_PARAM_CLIENTS:
            name = next(iter(kept))
            client = kept.pop(name)
            for attr in vars(client).values():
                if type(attr).__name__ == "Client":
                    with contextlib.suppress(Exception):
                        self.graph.node.destroy_client(attr)

    def answer(self, conn: socket.socket) -> None:
        conn.settimeout(_READ_S)
        data = b""
        with contextlib.suppress(OSError):
            while not data.endswith(b"\n"):
                chunk = conn.recv(65536)
                if not chunk:
                    break
                data += chunk
        try:
            req = json.loads(data or b"null")
        except ValueError:
            req = None
        op = req.get("op") if isinstance(req, dict) else None
        if op == "ping":
            reply = self.ping()
        elif op == "stop":
            self.stopping = True
            reply = {"stopping": True}
        elif op == "run" and isinstance(req.get("argv"), list):
            self.requests += 1
            reply = self.run([str(a) for a in req["argv"]])
            self.last_request = time.monotonic()
        else:
            reply = {"error": f"unknown request {data[:80]!r}"}
        conn.settimeout(_READ_S)
        with contextlib.suppress(OSError):
            conn.sendall(json.dumps(reply).encode() + b"\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="psp_ros.cli.daemon_server")
    parser.add_argument("--idle", type=float, default=daemon.IDLE_S)
    args = parser.parse_args(argv)
    path = daemon.socket_path()
    lock = (daemon.runtime_dir() / f"{path.stem}.lock").open("w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return 0  # another daemon of this graph runs, or is starting
    os.environ[daemon.NO_DAEMON_ENV] = "1"  # the verbs run here answer themselves
    with contextlib.suppress(FileNotFoundError):
        path.unlink()  # left by a daemon that was killed: we hold the lock
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    server.listen(16)
    me = Daemon(args.idle)

    def on_signal(signum: int, _frame: Any) -> None:
        me.stopping = True

    for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(s, on_signal)
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from psp_ros.cli import topic
    from psp_ros.cli.topic import Graph
    from psp_ros.ros.runtime import make_executor
    from psp_ros.ros.transport import use_default_transport

    use_default_transport()
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context=context)
    # As the direct path's node: the graph it shows holds the same topics.
    node = rclpy.create_node(f"_psp_ros_daemon_{os.getpid()}", context=context,
                             start_parameter_services=False)
    executor.add_node(node)
    me.graph = Graph(node, executor, warm=True)
    print(f"graph daemon {os.getpid()}: ROS_DOMAIN_ID {os.environ.get('ROS_DOMAIN_ID', '0')}"
          f", socket {path}, idle limit {args.idle:g} s", flush=True)
    try:
        me.graph.settle()  # the first answers come from a graph discovery has filled
        topic.share_graph(me.graph)
        me.last_request = time.monotonic()  # idle from now (a ping is no request)
        while not me.stopping and time.monotonic() - me.last_request < me.idle:
            # Discovery runs in the middleware's threads: between requests, only wait.
            ready, _, _ = select.select([server], [], [], 0.5)
            if ready:
                conn, _ = server.accept()
                with conn:
                    me.answer(conn)
    finally:
        with contextlib.suppress(OSError):
            path.unlink()
        server.close()
        topic.share_graph(None)
        with contextlib.suppress(Exception):
            executor.shutdown()
        with contextlib.suppress(Exception):
            node.destroy_node()
        rclpy.try_shutdown(context=context)
        print(f"graph daemon {os.getpid()}: stopped after {me.requests} requests", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
