"""What the opponents' defending costs, against opp_a, opp_b and idle (docs/experiments.md, Teams).

    python opp_strength.py

Goals per 100 s of non-planning and random-plans against opp_a, opp_b and 11 players
standing still (idle), and the goals the away team scored; 1 simulated hour x 3 seeds each.
"""
import numpy as np

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config

cfg = load_sim_config()
for home in ("non-planning", "random-plans"):
    for away in ("opp_a", "opp_b", "idle"):
        rates, against = [], 0
        for seed in (1, 2, 3):
            match = Match(home, away, cfg, seed)
            match.run(36000)
            ours, theirs = match.referee.score
            rates.append(ours / 36)
            against += theirs
        per_seed = ", ".join(f"{x:.2f}" for x in rates)
        print(f"{home:13s} v {away:6s}: {np.mean(rates):.2f} goals/100 s (seeds {per_seed}); "
              f"the away team scored {against} in 3 h")
