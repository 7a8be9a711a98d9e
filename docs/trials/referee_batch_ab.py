"""(b) or (c) with the referee under the normal policy vs SCHED_BATCH, interleaved.

python referee_batch_ab.py CYCLES HOME PLAYERS_PER_PROCESS ROUNDS
"""
import sys
from pathlib import Path

from psp_ros.cli import launch
from psp_ros.cli.bench_distributed import measure

cyc, home, ppp, rounds = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
env_for = launch.Launcher.env_for
def env_all(self, name):
    e = env_for(self, name)
    e["PSP_ROS_SCHED"] = "batch"
    return e
rates = {"ref_normal": [], "ref_batch": []}
for r in range(rounds):
    for mode in rates:
        launch.Launcher.env_for = env_all if mode == "ref_batch" else env_for
        s = measure(f"{mode}{r}", Path("/tmp/referee_batch_ab"), seed=1, max_cycles=cyc,
                    lockstep_timeout=5.0, home=home, away="opp_a", players_per_process=ppp)
        rates[mode].append(s["cycles_per_second"])
        print(mode, s["cycles_per_second"], flush=True)
print(home, ppp, {m: sorted(v) for m, v in rates.items()})
