"""(c) with and without send-together, interleaved.

python send_together_ab.py CYCLES HOME ROUNDS RUN_DIR
"""
import sys
from pathlib import Path

from psp_ros.cli import launch
from psp_ros.cli.bench_distributed import measure

cyc, home, rounds, run_dir = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), Path(sys.argv[4])
spawn = launch.Launcher.spawn
def spawn_apart(self, name, module, params, extra=None):
    if module == "psp_ros.ros.players_node":
        extra = [*(extra or []), "--no-send-together"]
    return spawn(self, name, module, params, extra)
rates = {"apart": [], "together": []}
for r in range(rounds):
    for mode in ("apart", "together"):
        launch.Launcher.spawn = spawn_apart if mode == "apart" else spawn
        s = measure(f"{mode}{r}", run_dir, seed=1, max_cycles=cyc, lockstep_timeout=5.0,
                    home=home, away="opp_a", players_per_process=11)
        rates[mode].append(s["cycles_per_second"])
        print(mode, s["cycles_per_second"], flush=True)
print({m: sorted(v) for m, v in rates.items()})
