"""A headless match per cycle, min of 5 x 3,000 cycles, three pairings:
python headless_per_cycle.py."""
import time

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config

cfg = load_sim_config()
for home, away in [("non-planning","opp_a"),("psp","opp_a"),("psp","opp_b")]:
    best = 1e9
    for _ in range(5):
        m = Match(home, away, cfg, 1)
        t = time.perf_counter()
        m.run(3000)
        best = min(best, time.perf_counter() - t)
    print(f"{home} vs {away}: {best/3000*1e6:.1f} us/cycle", flush=True)
