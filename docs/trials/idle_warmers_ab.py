"""(c) with and without a SCHED_IDLE busy loop pinned to each core, interleaved.

python idle_warmers_ab.py CYCLES ROUNDS RUN_DIR

A warmer only runs when its core has nothing else to run (SCHED_IDLE), so the core
never halts between the nodes' bursts; any node that wakes preempts it at once.
It is the user-space form of the guest's halt polling (haltpoll.guest_halt_poll_ns),
which idle_penalty.py shows would help. Measured: it makes (c) slower, not faster.
"""
import os
import subprocess
import sys
from pathlib import Path

from psp_ros.cli.bench_distributed import measure

WARMER = ("import os, sys\n"
          "os.sched_setaffinity(0, {int(sys.argv[1])})\n"
          "os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))\n"
          "while True:\n    pass\n")
cyc, rounds, run_dir = int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
rates: dict[str, list[float]] = {"plain": [], "warmers": []}
for r in range(rounds):
    for mode in ("plain", "warmers"):
        warmers = [] if mode == "plain" else [
            subprocess.Popen([sys.executable, "-c", WARMER, str(cpu)])
            for cpu in sorted(os.sched_getaffinity(0))]
        try:
            s = measure(f"{mode}{r}", run_dir, seed=1, max_cycles=cyc, lockstep_timeout=5.0,
                        home="non-planning", away="opp_a", players_per_process=11)
        finally:
            for w in warmers:
                w.kill()
                w.wait()
        rates[mode].append(s["cycles_per_second"])
        print(mode, s["cycles_per_second"], flush=True)
print({m: sorted(v) for m, v in rates.items()})
