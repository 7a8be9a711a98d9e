"""``psp-ros bench distributed``: lockstep cycles per second of the distributed match.

Three figures, each a real launched match (referee + players + opponent):
(a) the transport ceiling: the same 13-process graph with trivial (``idle``) brains
    that answer at once; (b) the full system, one process per node; (c) the 11 player
    nodes composed in one process. The rate is the referee's own, from the first step
    after kick-off to TIME_OVER (start-up excluded). The last line is one JSON object;
    its ``transport`` says what carried the data (``transport_in_use``).

On a shared machine one run says little: the rate of the same graph moves by a third
from one minute to the next. The three graphs run ``--repeat`` times (3 by default),
interleaved (a, b, c, a, b, c, ...), so that every round sees the same conditions; the
JSON gives each graph's median (and its best and every run), and b/a as the median of
the rounds' own ratios.

``--daemon`` adds (d), the full system again with the graph daemon on its graph
(psp_ros.cli.daemon) and a ``node list`` through it every second, in every round: d/b,
the median of the rounds' ratios, says whether the daemon slows a match. ``--monitor``
adds (e), the full system with ``psp-ros monitor`` following it and a page reading its
frames (a WebSocket client, as the browser's page is): e/b says whether an open monitor
holds the match back.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import tempfile
from pathlib import Path
from typing import Any

from psp_ros.args import given_path, seed


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``psp-ros bench distributed`` (registered by psp_ros.cli.bench)."""
    p.add_argument("--cycles", type=int, default=2000,
                   help="cycles per measurement (default 2000)")
    p.add_argument("--repeat", type=int, default=3,
                   help="rounds of the graphs, interleaved (default 3); the figures are the "
                        "medians, b/a the median of the rounds' ratios")
    p.add_argument("--monitor", action="store_true",
                   help="also (e): the full system with psp-ros monitor and an open page "
                        "(e/b: does watching slow the match?)")
    p.add_argument("--daemon", action="store_true",
                   help="also (d): the full system with the graph daemon running and asked "
                        "every second (d/b: does it slow the match?)")
    p.add_argument("--node-scheduling", choices=("batch", "normal"), default="batch",
                   help="policy of the player and opponent processes (default batch; "
                        "docs/performance.md)")
    p.add_argument("--seed", type=seed, default=1)
    p.add_argument("--home", default="psp",
                   help="team of the player nodes in (b) and (c) (default psp: the "
                        "learning players, as make demo runs them; non-planning: "
                        "players without plans or learners)")
    p.add_argument("--away", default="opp_a", help="team of the opponent node")
    p.add_argument("--run-dir", type=given_path, default=None,
                   help="keep the three runs' logs here (default: a temporary folder)")
    p.set_defaults(func=run)


def transport_in_use(env: dict[str, str] | None = None) -> str:
    """The Fast DDS transport the launched nodes use, as the environment decides it.

    ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` makes rmw_fastrtps install shared memory
    and UDPv4 itself, whatever ``FASTDDS_BUILTIN_TRANSPORTS`` says (docs/ros.md).
    """
    from psp_ros.ros.transport import DEFAULT_TRANSPORTS, TRANSPORTS_ENV

    env = os.environ if env is None else env
    if env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").upper() == "LOCALHOST":
        return "SHM+UDPv4 (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST)"
    return env.get(TRANSPORTS_ENV, DEFAULT_TRANSPORTS)


def measure(name: str, run_dir: Path, with_daemon: bool = False, with_monitor: bool = False,
            **cfg: Any) -> dict[str, Any]:
    """Launch one match quietly and return the referee's summary; ``with_daemon``: the
    graph daemon runs meanwhile and answers a ``node list`` every second;
    ``with_monitor``: ``psp-ros monitor`` follows it, with a page open."""
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.supervisor import Launcher

    launcher = Launcher(load_match_config(None, **cfg), run_dir / name, out=io.StringIO(),
                        status_stream=None)
    if with_daemon:
        code, summary = _with_daemon(launcher.run)
    elif with_monitor:
        code, summary = _with_monitor(launcher.run, run_dir / f"{name}_monitor.log")
    else:
        code, summary = launcher.run()
    if code != 0 or summary is None:
        raise RuntimeError(f"bench run {name!r} failed (exit {code}); see {run_dir / name}")
    return summary


def _with_daemon(play: Any) -> Any:
    """``play()`` with the graph daemon started before and stopped after, asked for the
    node list every second meanwhile (as a user watching the match would)."""
    import threading

    from psp_ros.cli import daemon

    if daemon.start() is None:
        raise RuntimeError(f"the graph daemon did not start; its log: {daemon.log_path()}")
    done = threading.Event()

    def ask() -> None:
        while not done.wait(1.0):
            daemon.request({"op": "run", "argv": ["node", "list"]}, 30.0)

    asker = threading.Thread(target=ask, daemon=True)
    asker.start()
    try:
        return play()
    finally:
        done.set()
        asker.join(timeout=35.0)
        daemon.stop()


def _with_monitor(play: Any, log_path: Path) -> Any:
    """``play()`` with ``psp-ros monitor`` running and a page reading every frame it
    sends (a WebSocket client on /ws, as the browser's page is)."""
    import re
    import signal
    import subprocess
    import sys
    import threading
    import time

    with log_path.open("wb") as log:
        proc = subprocess.Popen([sys.executable, "-m", "psp_ros.cli.main", "monitor",
                                 "--port", "0"], stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    done = threading.Event()
    try:
        deadline = time.monotonic() + 60.0
        url = None
        while url is None and time.monotonic() < deadline and proc.poll() is None:
            m = re.search(r"monitor: http://([^/\s]+)/", log_path.read_text())
            url = m.group(1) if m else None
            time.sleep(0.1)
        if url is None:
            raise RuntimeError(f"psp-ros monitor did not start; see {log_path}")

        frames = [0]

        def page() -> None:
            from websockets.exceptions import ConnectionClosed
            from websockets.sync.client import connect

            # Frames come only when the picture changed: none before kick-off or after
            # TIME_OVER, so a wait for one may time out without anything being wrong.
            with connect(f"ws://{url}/ws") as ws:
                while not done.is_set():
                    try:
                        ws.recv(timeout=1.0)
                        frames[0] += 1
                    except TimeoutError:
                        continue
                    except ConnectionClosed:  # the monitor stopped (the match is over)
                        break

        reader = threading.Thread(target=page, daemon=True)
        reader.start()
        code, summary = play()
        if summary is not None:
            summary = {**summary, "monitor_frames": frames[0]}
        return code, summary
    finally:
        done.set()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=30)


def run(args: argparse.Namespace) -> int:
    if args.cycles < 100:
        raise ValueError("--cycles must be >= 100")
    if args.repeat < 1:
        raise ValueError("--repeat must be >= 1")
    common = {"seed": args.seed, "max_cycles": args.cycles, "lockstep_timeout": 5.0,
              "node_scheduling": args.node_scheduling}
    cases = {
        "transport_ceiling": {**common, "home": "idle", "away": "idle",
                              "players_per_process": 1},
        "full_13_processes": {**common, "home": args.home, "away": args.away,
                              "players_per_process": 1},
        "players_in_one_process": {**common, "home": args.home, "away": args.away,
                                   "players_per_process": 11},
    }
    if args.daemon:
        cases["full_with_daemon"] = cases["full_13_processes"]
    if getattr(args, "monitor", False):
        cases["full_with_monitor"] = cases["full_13_processes"]
    from psp_ros.launch.config import check_config, load_match_config

    for cfg in cases.values():  # a bad team name is one error now, not after a graph ran
        check_config(load_match_config(None, **cfg))
    runs: dict[str, list[float]] = {k: [] for k in cases}
    page_frames: list[int] = []  # (e): the frames its page received, per round
    misses: dict[str, int] = dict.fromkeys(cases, 0)
    print(f"bench distributed: {args.repeat} round(s) of {len(cases)} graphs, "
          f"{args.cycles} cycles each, interleaved", flush=True)
    with tempfile.TemporaryDirectory(prefix="psp_bench_") as tmp:
        root = args.run_dir or Path(tmp)
        for round_ in range(args.repeat):
            for label, cfg in cases.items():
                name = label if args.repeat == 1 else f"{label}_{round_ + 1}"
                s = measure(name, root, with_daemon=label == "full_with_daemon",
                            with_monitor=label == "full_with_monitor", **cfg)
                runs[label].append(float(s["cycles_per_second"]))
                if "monitor_frames" in s:  # the page read the match as it went
                    page_frames.append(int(s["monitor_frames"]))
                misses[label] += int(s["misses"]["total"])
                where = "" if args.repeat == 1 else f"round {round_ + 1}/{args.repeat}  "
                print(f"{where}{label:24s} {runs[label][-1]:8.1f} cycles/s  ({s['cycles']} "
                      f"cycles, {s['wall_seconds']} s, misses {s['misses']['total']})",
                      flush=True)
    a, b, c = (statistics.median(runs[k]) for k in list(cases)[:3])
    ratios = [rb / ra for ra, rb in zip(runs["transport_ceiling"], runs["full_13_processes"],
                                        strict=True) if ra]
    result: dict[str, Any] = {
        "bench": "distributed", "cycles": args.cycles, "repeat": args.repeat,
        "a_transport_ceiling_cycles_per_s": round(a, 1),
        "b_full_13_processes_cycles_per_s": round(b, 1),
        "c_players_in_one_process_cycles_per_s": round(c, 1),
        "b_over_a": round(statistics.median(ratios), 3) if ratios else None,
        "misses": misses, "transport": transport_in_use(),
        "node_scheduling": args.node_scheduling,
        # (b) and (c): which teams they played (a plays idle against idle)
        "home": args.home, "away": args.away,
    }
    if args.daemon:
        d_ratios = [rd / rb for rb, rd in zip(runs["full_13_processes"],
                                              runs["full_with_daemon"], strict=True) if rb]
        result["d_full_with_daemon_cycles_per_s"] = round(
            statistics.median(runs["full_with_daemon"]), 1)
        result["d_over_b"] = round(statistics.median(d_ratios), 3)
    if getattr(args, "monitor", False):
        e_ratios = [re_ / rb for rb, re_ in zip(runs["full_13_processes"],
                                                runs["full_with_monitor"], strict=True) if rb]
        result["e_full_with_monitor_cycles_per_s"] = round(
            statistics.median(runs["full_with_monitor"]), 1)
        result["e_over_b"] = round(statistics.median(e_ratios), 3)
        result["e_page_frames"] = page_frames
    if args.repeat > 1:
        print(f"medians of {args.repeat} rounds: a {a:.1f}, b {b:.1f}, c {c:.1f} cycles/s; "
              f"b/a {result['b_over_a']}"
              + (f"; d {result['d_full_with_daemon_cycles_per_s']:.1f}, d/b "
                 f"{result['d_over_b']}" if args.daemon else "")
              + (f"; e {result['e_full_with_monitor_cycles_per_s']:.1f}, e/b "
                 f"{result['e_over_b']} (page frames {page_frames})"
                 if getattr(args, "monitor", False) else ""), flush=True)
        result["best"] = {k: max(v) for k, v in runs.items()}
        result["runs"] = runs
    print(json.dumps(result))
    return 0
