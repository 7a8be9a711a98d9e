"""``psp-ros bench inspector``: how long the graph verbs take, with the graph daemon and
without it (``--no-daemon``), side by side.

It launches a match (players in one process, no cycle limit) in this ROS domain, and
once it has kicked off runs each verb as a user would, a new ``psp-ros`` process each
time: ``--repeat`` times with ``--no-daemon`` and, after one call that starts the
daemon, ``--repeat`` times through it, interleaved. Then it stops the match, waits until
its referee has left the graph, and times the answer "no such node" both ways. Each
figure is the median of its runs, in wall-clock seconds from the process's start to its
exit. The last line is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

VERBS = (("topic", "list"), ("node", "list"), ("topic", "info", "/psp/world_state"),
         ("node", "info", "referee"), ("param", "get", "referee", "seed"))
ABSENT = (("node", "info", "referee"), ("param", "get", "referee", "seed"))
KICK_OFF_S = 120.0  # the launched match kicks off within this


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``psp-ros bench inspector`` (registered by psp_ros.cli.bench)."""
    p.add_argument("--repeat", type=int, default=3,
                   help="runs of each verb on each path (default 3); figures are medians")
    p.set_defaults(func=run)


def timed(args: tuple[str, ...], env: dict[str, str]) -> tuple[float, int]:
    """(seconds, exit code) of ``psp-ros ARGS`` in a new process."""
    began = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "psp_ros.cli.main", *args], env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    return time.monotonic() - began, proc.returncode


def _measure(verbs: tuple[tuple[str, ...], ...], repeat: int, env: dict[str, str],
             expect: int) -> dict[str, dict[str, float]]:
    """{verb: {"daemon": s, "direct": s}}, medians of ``repeat`` interleaved runs; a run
    whose exit code is not ``expect`` is an error (the figure would time something else)."""
    times: dict[str, dict[str, list[float]]] = {" ".join(v): {"daemon": [], "direct": []}
                                                for v in verbs}
    for _ in range(repeat):
        for verb in verbs:
            for path, extra in (("daemon", ()), ("direct", ("--no-daemon",))):
                seconds, code = timed(verb + extra, env)
                if code != expect:
                    raise RuntimeError(f"psp-ros {' '.join(verb + extra)} exited {code}, "
                                       f"not {expect}")
                times[" ".join(verb)][path].append(seconds)
    return {v: {p: round(statistics.median(s), 3) for p, s in paths.items()}
            for v, paths in times.items()}


def _table(title: str, figures: dict[str, dict[str, float]]) -> None:
    print(f"{title}\n  {'verb':34s} {'daemon':>8s} {'direct':>8s}  direct/daemon")
    for verb, f in figures.items():
        print(f"  {verb:34s} {f['daemon']:7.2f}s {f['direct']:7.2f}s  "
              f"{f['direct'] / f['daemon']:6.1f}x", flush=True)


def run(args: argparse.Namespace) -> int:
    from psp_ros.cli import daemon
    from psp_ros.ros.transport import domain_shown

    if args.repeat < 1:
        raise ValueError("--repeat must be >= 1")
    env = {k: v for k, v in os.environ.items() if k != daemon.NO_DAEMON_ENV}
    print(f"bench inspector: a match in ROS_DOMAIN_ID {domain_shown()}, each verb "
          f"{args.repeat}x with the graph daemon and {args.repeat}x without", flush=True)
    daemon.stop(env)  # the first served call below starts it afresh
    with tempfile.TemporaryDirectory(prefix="psp_bench_inspector_") as tmp:
        run_dir = Path(tmp) / "run"
        log = (Path(tmp) / "launch.log").open("wb")
        match = subprocess.Popen(
            [sys.executable, "-m", "psp_ros.cli.main", "launch", "--quiet", "--run-dir",
             str(run_dir), "--max-cycles", "0", "--players-per-process", "11"],
            env=env, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True)
        try:
            referee_log = run_dir / "referee.log"
            deadline = time.monotonic() + KICK_OFF_S
            while not (referee_log.exists() and "kick-off" in referee_log.read_text()):
                if match.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"the match did not kick off (launcher exit "
                                       f"{match.poll()}); see {tmp}/launch.log")
                time.sleep(0.1)
            first, _ = timed(VERBS[0], env)  # starts the daemon, which settles once
            print(f"first call (starts the daemon): {first:.2f} s", flush=True)
            running = _measure(VERBS, args.repeat, env, expect=0)
            _table("with a match running (seconds, median):", running)
        finally:
            if match.poll() is None:
                os.killpg(match.pid, signal.SIGINT)
            match.wait(timeout=120)
            log.close()
    # The referee said goodbye on its way out: the daemon's graph has lost it.
    gone = time.monotonic() + 30.0
    while timed(ABSENT[0], env)[1] != 1 and time.monotonic() < gone:
        time.sleep(0.5)
    absent = _measure(ABSENT, args.repeat, env, expect=1)
    _table("no such node, no match running (seconds, median):", absent)
    daemon.stop(env)
    print(json.dumps({"bench": "inspector", "repeat": args.repeat, "first_call_s":
                      round(first, 3), "match_running": running, "no_such_node": absent}))
    return 0

