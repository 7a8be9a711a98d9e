"""CPU a (b) graph burns per lockstep cycle (session 13).

    python graph_cpu.py SHORT LONG HOME AWAY RUN_DIR

Runs the 13-process graph (one process per node) twice, SHORT and LONG cycles, and
takes the difference of the CPU time of all its processes (user and system, from the
launcher's RUSAGE_CHILDREN), so that start-up and shut-down cancel out.
"""
import resource
import sys
import time
from pathlib import Path

from psp_ros.cli.bench_distributed import measure

short, long_, home, away = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
out = Path(sys.argv[5])
runs = []
for cycles in (short, long_):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.monotonic()
    s = measure("x", out, seed=1, max_cycles=cycles, lockstep_timeout=5.0, home=home,
                away=away, players_per_process=1)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    runs.append((after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime,
                 time.monotonic() - t, s["cycles_per_second"]))
(u0, s0, w0, r0), (u1, s1, w1, r1) = runs
n = long_ - short
print(f"{home} v {away}: {r0:.0f} / {r1:.0f} cycles/s; per cycle of the difference: "
      f"user {(u1 - u0) / n * 1e6:.0f} µs, system {(s1 - s0) / n * 1e6:.0f} µs, "
      f"wall {(w1 - w0) / n * 1e6:.0f} µs")
