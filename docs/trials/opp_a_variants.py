"""Screen variants of opp_a's defence (session 16): python opp_a_variants.py [HOURS]

For each variant of OppA.style, plays 1 h (or HOURS) on seeds 11 and 12 of:
non-planning, and psp with theta held at uniform (0, 0, 0), centre (-16, -16, 0) and
wings (8, 8, 0), pool30, two matches at a time. Prints the mean goals per 100 s of each
and the centre's ratio to the uniform choice and to non-planning: how much a plan choice
could gain against that defence, before any learning.
"""
import sys
from dataclasses import replace
from multiprocessing import get_context

import numpy as np

from psp_ros.config import config_dir
from psp_ros.experiments.match import Match, build_team
from psp_ros.learning import load_learner_config
from psp_ros.teams.opponents import OppA

CFG_HOURS = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
CYCLES = int(CFG_HOURS * 36000)
SEEDS = (11, 12)
BASE = OppA.style.formation


def centre_backs(y: float) -> tuple[tuple[float, float], ...]:
    """opp_a's formation with its centre backs y m off the axis (9 in opp_a)."""
    f = list(BASE)
    f[2], f[3] = (BASE[2][0], y), (BASE[3][0], -y)
    return tuple(f)


VARIANTS = {
    "opp_a": {},
    "cb_press20": {"press_cycles_centre": 20},
    "wing_press50": {"press_cycles": 50},
    "pcc11": {"press_cycles_centre": 11},
    "pcc14": {"press_cycles_centre": 14},
    "cb6": {"formation": centre_backs(6.0)},
    "cb4": {"formation": centre_backs(4.0)},
    "cb6_pcc11": {"formation": centre_backs(6.0), "press_cycles_centre": 11},
}
TEAMS = {"non": None, "uni": (0.0, 0.0, 0.0), "cen": (-16.0, -16.0, 0.0),
         "wing": (8.0, 8.0, 0.0)}


def job(args: tuple[str, str, int]) -> tuple[str, str, int, float]:
    from psp_ros.sim.config import load_sim_config

    variant, team, seed = args
    cfg = load_sim_config()
    cls = type("OppVariant", (OppA,), {"style": replace(OppA.style, **VARIANTS[variant])})
    theta = TEAMS[team]
    if theta is None:
        home = "non-planning"
    else:
        learner = replace(load_learner_config(config_dir() / "learning.yaml"),
                          theta_init=theta, update_every=CYCLES + 1)

        def home(rng, learner=learner):
            return build_team("psp", cfg, rng, pool="config/plans/pool30", learning=learner)
    match = Match(home, lambda rng: cls(cfg, rng), cfg, seed)
    match.run(CYCLES)
    return variant, team, seed, match.referee.score[0] * 1000 / CYCLES


if __name__ == "__main__":
    jobs = [(v, t, s) for v in VARIANTS for t in TEAMS for s in SEEDS]
    with get_context("fork").Pool(2) as pool:
        results = pool.map(job, jobs)
    for v in VARIANTS:
        rate = {t: np.mean([r[3] for r in results if r[0] == v and r[1] == t]) for t in TEAMS}
        cells = "  ".join(f"{t} {rate[t]:.2f}" for t in TEAMS)
        print(f"{v:13s} {cells}  cen/uni {rate['cen'] / rate['uni']:.2f}  "
              f"cen/non {rate['cen'] / rate['non']:.2f}", flush=True)
