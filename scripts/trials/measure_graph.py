"""One launched lockstep graph's rate, for A/B runs (docs/performance.md; ab_trees.py, shm_ab.sh).

    python measure_graph.py CYCLES HOME AWAY PLAYERS_PER_PROCESS RUN_DIR
"""
import sys
from pathlib import Path

from psp_ros.cli.bench_distributed import measure

cyc=int(sys.argv[1])
home=sys.argv[2]
away=sys.argv[3]
ppp=int(sys.argv[4])
s=measure("x", Path(sys.argv[5]), seed=1, max_cycles=cyc, lockstep_timeout=5.0, home=home,
          away=away, players_per_process=ppp)
print(home, away, ppp, s["cycles_per_second"])
