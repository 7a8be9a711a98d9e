"""What a PSP decision costs, warm, part by part (docs/performance.md).

    python decision_parts.py [TREE]

Records the states at which a psp player decides in a 3,000-cycle match against opp_a,
then times over them (best of the passes): the active plans (screens, role maps, bound
conditions), each active plan's features (the roll-out: ball_path), and both as the
team computes them. TREE: a working tree to import instead of the editable install.
"""
import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

import psp_ros.teams.planning as P
from psp_ros.experiments.match import Match
from psp_ros.plans.eval import EvalContext, no_roles
from psp_ros.plans.features import ball_path, features_of
from psp_ros.ros.brain import make_player_brain
from psp_ros.sim.config import load_sim_config

cfg = load_sim_config()
m = Match("psp", "opp_a", cfg, 1)
states = [m.state] + [m.step() for _ in range(3000)]
decided = []
original = P.PlanningTeam._decide


def recording(self, shared):
    decided.append(shared)
    return original(self, shared)


P.PlanningTeam._decide = recording
brain = make_player_brain("psp", cfg, 1, 5)
for s in states:
    brain.act(s)
P.PlanningTeam._decide = original
team = brain.team
plans = team.executor.plans
jobs = [(team.compiled[i], s, b) for s in decided for i, b in team.executor.active(s)]
print(f"psp_ros from {P.__file__}: {len(decided)} decisions, "
      f"{len(jobs) / len(decided):.2f} active plans each, pool of {len(plans)}")


def best(f, per: int, rounds: int = 5) -> float:
    f()
    times = []
    for _ in range(rounds):
        t = time.perf_counter_ns()
        f()
        times.append((time.perf_counter_ns() - t) / per / 1e3)
    return min(times)


def team_path():
    for s in decided:
        P._last_active[0] = None
        team._active_plans(s)


def screens():
    for s in decided:
        u = no_roles(s, plans[0].pitch)
        for p in plans:
            p.screen(u)


passing = [(p, s) for s in decided for p in plans if p.screen(no_roles(s, p.pitch))]


def maps_and_bound():
    for p, s in passing:
        binding = p.roles.map(s)
        if binding is not None and p.bound is not None:
            p.bound(EvalContext(s, p.pitch, binding))


print(f"a decision's active plans and features (the team's path): "
      f"{best(team_path, len(decided)):.0f} µs")
active = best(lambda: [team.executor.active(s) for s in decided], len(decided))
print(f"  active plans: {active:.0f} µs (screens {best(screens, len(decided)):.0f}, role "
      f"maps and bound conditions {best(maps_and_bound, len(decided)):.0f})")
features = best(lambda: [features_of(p, s, b) for p, s, b in jobs], len(jobs))
paths = best(lambda: [ball_path(p, s, b) for p, s, b in jobs], len(jobs))
print(f"  features_of: {features:.1f} µs a plan (ball_path {paths:.1f})")
