"""A player brain's warm time by kind of cycle, and the opponent's (docs/performance.md).

    python psp_cycle_kinds.py [UNUM]

Plays a 3,000-cycle psp match against opp_a, then times player UNUM's brain (psp and
non-planning) over its states, best of 5 passes per cycle. A psp cycle is "decide"
when the learner chose a plan in it, "run" when a plan is running, else "free" (a
decision point that found no active plan is a free cycle too). Also prints the warm
time a cycle of the opponents' brains (all 11 of them, on the mirrored state).
"""
import statistics as st
import sys
import time

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_away_team, make_player_brain
from psp_ros.sim.config import load_sim_config

unum = int(sys.argv[1]) if len(sys.argv) > 1 else 5
cfg = load_sim_config()
m = Match("psp", "opp_a", cfg, 1)
states = [m.state] + [m.step() for _ in range(3000)]
for home in ("psp", "non-planning"):
    best, kinds = None, []
    for _ in range(5):
        brain = make_player_brain(home, cfg, 1, unum)
        team, times, kinds = brain.team, [], []
        for s in states:
            before = team.chooser.decisions if home == "psp" else 0
            t = time.perf_counter_ns()
            brain.act(s)
            times.append(time.perf_counter_ns() - t)
            if home != "psp":
                kinds.append("all")
            elif team.chooser.decisions != before:
                kinds.append("decide")
            else:
                kinds.append("run" if team.run is not None else "free")
        best = times if best is None else [min(a, b) for a, b in zip(best, times, strict=True)]
    print(f"{home}: {sum(best) / len(best) / 1e3:.1f} µs a cycle")
    for kind in sorted(set(kinds)):
        v = [t for t, k in zip(best, kinds, strict=True) if k == kind]
        print(f"  {kind:7s} {len(v):5d} cycles, median {st.median(v) / 1e3:6.1f} µs, "
              f"mean {st.mean(v) / 1e3:6.1f} µs")
for name in ("opp_a", "opp_b"):
    best_mean = 1e18
    for _ in range(4):
        opp = make_away_team(name, cfg, 1)
        t = time.perf_counter_ns()
        for s in states:
            opp.act(s.mirrored())
        best_mean = min(best_mean, (time.perf_counter_ns() - t) / len(states))
    print(f"{name} (11 players, with the mirroring): {best_mean / 1e3:.1f} µs a cycle")
