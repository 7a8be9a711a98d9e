"""The 11 composed player brains of graph (c), warm, a cycle (docs/performance.md).

    python eleven_brains.py [time|prof] [TREE]

Plays a 3,000-cycle psp match against opp_a, then asks 11 copies of the home team
(psp, then non-planning), one per player, for their rows on every state, as the 11
player nodes of (c) do; best of 3 passes. ``prof`` prints a cProfile of the last psp
pass. TREE: a working tree to import instead of the editable install.
"""
import cProfile
import pstats
import sys
import time

if len(sys.argv) > 2:
    sys.path.insert(0, sys.argv[2])
from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_player_brain
from psp_ros.sim.config import load_sim_config

cfg = load_sim_config()
m = Match("psp", "opp_a", cfg, 1)
states = [m.state] + [m.step() for _ in range(3000)]
mode = sys.argv[1] if len(sys.argv) > 1 else "time"
for home in ("psp", "non-planning"):
    best = 1e18
    for rep in range(3):
        brains = [make_player_brain(home, cfg, 1, u) for u in range(1, 12)]
        if mode == "prof" and rep == 2 and home == "psp":
            pr = cProfile.Profile()
            pr.enable()
        t = time.perf_counter_ns()
        for s in states:
            for b in brains:
                b.act(s)
        best = min(best, time.perf_counter_ns() - t)
        if mode == "prof" and rep == 2 and home == "psp":
            pr.disable()
            pstats.Stats(pr).sort_stats("tottime").print_stats(45)
    print(f"{home}: 11 brains {best/len(states)/1e3:.1f} µs a cycle")
