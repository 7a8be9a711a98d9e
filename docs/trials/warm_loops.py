"""The warm-loop figures of session 10, for one checkout: python warm_loops.py [TREE]

Per cycle (or per call), best of three rounds over the states of a 3,000-cycle match:
eleven copies of a team each giving its own row (``act_for``) on one shared state, as
the composed player nodes do; the world-state decode; the opponent's team-command
encode; the active plans of pool30 for one state. Run it once per tree (TREE, a
working tree such as `git worktree add /tmp/base 5cc44e5`, is imported instead of the
editable install) to compare code before and after.
"""
import sys
import time

if len(sys.argv) > 1:
    sys.path.insert(0, sys.argv[1])

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_home_team
from psp_ros.ros.codec import (
    WorldStateEncoder,
    team_commands_to_serialized,
    world_state_from_serialized,
)
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import Commands

cfg = load_sim_config()


def states_of(home: str) -> list:
    m = Match(home, "opp_a", cfg, 1)
    out = []
    for _ in range(3000):
        m.run(1)
        out.append(m.state)
    return out


def best_of(f, n: int, setup=lambda: None) -> float:
    """Best of three rounds of ``f(setup())``, in us per item of n."""
    times = []
    for _ in range(3):
        arg = setup()
        t = time.perf_counter()
        f(arg)
        times.append((time.perf_counter() - t) / n * 1e6)
    return min(times)


for home in ("non-planning", "psp"):
    states = states_of(home)

    def eleven_rows(teams, states=states):
        for s in states:
            for i, team in enumerate(teams):
                team.act_for(s, i)

    def fresh(home=home):  # new copies each round: their learners start over
        return [make_home_team(home, cfg, 1) for _ in range(11)]

    print(f"{home}: eleven copies' act_for on one shared state "
          f"{best_of(eleven_rows, len(states), fresh):.0f} us a cycle", flush=True)
data = [WorldStateEncoder().encode(s) for s in states[::10]]
decode = best_of(lambda _: [world_state_from_serialized(d) for d in data], len(data))
print("psp_ros from", sys.modules["psp_ros"].__file__)
print(f"world-state decode {decode:.1f} us")
idle = Commands.idle()
encode = best_of(lambda _: [team_commands_to_serialized(5, 1, idle) for _ in range(3000)], 3000)
print(f"team command encode {encode:.1f} us")
executor = make_home_team("psp", cfg, 1).executor
few = states[::3]
active = best_of(lambda _: [executor.active(s) for s in few], len(few))
print(f"active plans of pool30 {active:.0f} us a state")
