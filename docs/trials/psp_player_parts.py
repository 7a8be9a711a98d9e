"""Where a PSP player's cycle goes, warm (session 12): python psp_player_parts.py [UNUM]

Plays a 3,000-cycle psp match against opp_a, then times one player's brain over its
states (after three warm-up passes), with the team's parts wrapped: observe (reward,
plan progress, decisions), the decisions alone, the team view, the individual orders,
the plan's stage commands. Prints µs per cycle and per call.
"""
import sys
import time
from collections import defaultdict

import psp_ros.teams.planning as P
from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_player_brain
from psp_ros.sim.config import load_sim_config

unum = int(sys.argv[1]) if len(sys.argv) > 1 else 5
cfg = load_sim_config()
m = Match("psp", "opp_a", cfg, 1)
states = [m.state] + [m.step() for _ in range(3000)]
acc: dict[str, float] = defaultdict(float)
cnt: dict[str, int] = defaultdict(int)


def wrap(obj, name, label):
    f = getattr(obj, name)

    def timed(*a, **k):
        t = time.perf_counter_ns()
        r = f(*a, **k)
        acc[label] += time.perf_counter_ns() - t
        cnt[label] += 1
        return r
    setattr(obj, name, timed)


wrap(P.PlanningTeam, "observe", "observe")
wrap(P.PlanningTeam, "_decide", "decide")
wrap(P.PlanningTeam, "individual_orders", "individual_orders")
wrap(P.TeamView, "build", "view")
for _ in range(3):
    warm = make_player_brain("psp", cfg, 1, unum)
    for s in states:
        warm.act(s)
acc.clear()
cnt.clear()
b = make_player_brain("psp", cfg, 1, unum)
wrap(b.team.executor, "command", "plan command")
wrap(b.team.executor, "advance", "plan advance")
wrap(b.team.chooser, "reward", "learner reward")
t = time.perf_counter_ns()
for s in states:
    b.act(s)
total = time.perf_counter_ns() - t
n = len(states)
print(f"player {unum}: {total / n / 1e3:.1f} µs a cycle")
for k in acc:
    print(f"  {k:18s} {acc[k] / n / 1e3:6.2f} µs a cycle, {cnt[k]:5d} calls, "
          f"{acc[k] / max(cnt[k], 1) / 1e3:7.1f} µs a call")
