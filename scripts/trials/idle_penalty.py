"""What a wait costs on this VM: a cycle's CPU with and without a sleep (docs/performance.md).

CPU time of a headless match cycle (the referee's step and both teams' act), with and
without a sleep after each cycle.

python idle_penalty.py [CYCLES] [NAP_MS ...]     (default 4000 cycles, naps 0 and 0.7 ms)

The distributed graph sleeps like this between cycles in every process: each waits for
the others' messages. Per-cycle CPU time (thread_time, so waiting is not counted):
median and mean of cycles 500 on, for the whole cycle and for Referee.step alone.
"""
import sys
import time

import numpy as np

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee

cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
naps = [float(a) / 1000 for a in sys.argv[2:]] or [0.0, 0.0007]
cfg = load_sim_config()
step = Referee.step
step_cpu: list[int] = []


def timed_step(self, commands):
    t = time.thread_time_ns()
    state = step(self, commands)
    step_cpu.append(time.thread_time_ns() - t)
    return state


Referee.step = timed_step
for nap in naps:
    m = Match("non-planning", "opp_a", cfg, 1)
    step_cpu.clear()
    cycle_cpu = []
    for _ in range(cycles):
        t = time.thread_time_ns()
        m.run(1)
        cycle_cpu.append(time.thread_time_ns() - t)
        if nap:
            time.sleep(nap)
    c = np.array(cycle_cpu[500:]) / 1000
    s = np.array(step_cpu[500:]) / 1000
    print(f"sleep {nap * 1000:.1f} ms after each cycle: cycle CPU median {np.median(c):.0f} us "
          f"(mean {c.mean():.0f}), Referee.step median {np.median(s):.0f} us "
          f"(mean {s.mean():.0f})", flush=True)
