"""A player brain per cycle, min of 5 passes over recorded states:
python brain_per_player.py HOME AWAY CYCLES."""
import sys
import time

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_player_brain
from psp_ros.sim.config import load_sim_config

home, away, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
cfg = load_sim_config()
m = Match(home, away, cfg, 1)
states = [m.state] + [m.step() for _ in range(n)]
best = {}
for _ in range(5):
    for unum in (1, 5, 10):
        b = make_player_brain(home, cfg, 1, unum)
        t = time.perf_counter()
        for s in states:
            b.act(s)
        dt = (time.perf_counter() - t) / len(states) * 1e6
        best[unum] = min(best.get(unum, 1e9), dt)
print(home, {k: round(v, 1) for k, v in best.items()})
