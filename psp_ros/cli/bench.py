"""``psp-ros bench``: speed figures. The last line printed is one JSON object."""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from psp_ros.args import positive_float, seed
from psp_ros.cli import bench_distributed
from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee
from psp_ros.sim.state import CYCLES_PER_SECOND, N_PLAYERS, Commands


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="measure speed (cycles per second)")
    which = p.add_subparsers(dest="which", required=True,
                             metavar="{headless,distributed,network,soak,env,inspector}")
    h = which.add_parser("headless", help="a full 11-v-11 non-planning vs OppA match, one "
                         "core, against the referee and physics alone")
    h.add_argument("--seconds", type=positive_float, default=600.0,
                   help="simulated seconds per measurement (default 600)")
    h.add_argument("--seed", type=seed, default=1,
                   help="seed of both measurements' matches (default 1)")
    h.set_defaults(func=headless)
    d = which.add_parser("distributed", help="lockstep cycles/s of the distributed match: "
                         "transport ceiling, 13 processes, players in one process")
    bench_distributed.add_arguments(d)
    from psp_ros.cli import bench_network

    n = which.add_parser("network", help="lockstep cycles/s across two network namespaces "
                         "(root) at 0, 1 and 5 percent UDP loss, with misses")
    bench_network.add_arguments(n)
    from psp_ros.cli import bench_soak

    s = which.add_parser("soak", help="RSS and open fds of every node process of a long "
                         "distributed PSP match: growth from a fifth of the match to its end")
    bench_soak.add_arguments(s)
    from psp_ros.cli import bench_inspector

    i = which.add_parser("inspector", help="seconds per topic/node/param verb, through the "
                         "graph daemon and without it, beside a running match")
    bench_inspector.add_arguments(i)
    from psp_ros.cli import bench_env

    e = which.add_parser("env", help="steps/s of the PettingZoo env (Parallel, AEC, "
                         "SuperSuit vector env) beside the headless match's cycles/s")
    bench_env.add_arguments(e)


def _rate(fn, cycles: int) -> float:
    start = time.perf_counter()
    fn(cycles)
    return cycles / (time.perf_counter() - start)


def headless(args: argparse.Namespace) -> int:
    cfg = load_sim_config()
    cycles = round(args.seconds * CYCLES_PER_SECOND)

    def world_only(n: int) -> None:
        # Baseline in the same process: the referee and physics alone, every player dashing.
        ref = Referee(cfg, np.random.default_rng(args.seed))
        cmd = Commands.idle(N_PLAYERS)
        cmd.kind[:] = 1
        cmd.power[:] = 60.0
        for _ in range(n):
            ref.step(cmd)

    def full(n: int) -> None:
        Match("non-planning", "opp_a", cfg, args.seed).run(n)

    # First calls (numba's kernels, the brains' first paths) out of both timings, so
    # that a short --seconds does not charge them to whichever runs first.
    world_only(100)
    full(100)
    world = _rate(world_only, cycles)
    match = _rate(full, cycles)
    print(f"world only (referee + physics, 22 dashing players): {world:,.0f} cycles/s")
    print(f"full match (non-planning vs opp_a, both brains):     {match:,.0f} cycles/s "
          f"= {match / CYCLES_PER_SECOND:,.0f}x real time; {match / world:.2f} of world only")
    print(json.dumps({"bench": "headless", "cycles": cycles, "world_cycles_per_s": round(world),
                      "match_cycles_per_s": round(match),
                      "realtime_factor": round(match / CYCLES_PER_SECOND),
                      "match_over_world": round(match / world, 3)}))
    return 0
