"""What a plan choice could gain against variants of opp_a's defence (docs/experiments.md, Teams).

    python scripts/trials/opp_a_variants.py [HOURS] [VARIANT ...]

For each variant of OppA.style (default: all of VARIANTS), plays HOURS (default 2) on
seeds 11 and 12 of: non-planning, and psp with theta held at uniform (0, 0, 0), centre
(-8, -8, 0) and wings (8, 8, 0), pool30, two matches at a time. Prints the mean goals
per 100 s of each, and the centre's ratio to the better of non-planning and the uniform
choice: how much a plan choice could gain against that defence, before any learning.

Every variant names both press ranges, since it replaces fields of the present style.
``before_cc6d6c9`` is opp_a as it was until commit cc6d6c9 (wing press 30 cycles,
centre 8), ``opp_a`` the present one (40 and 4); the rest are the other variants tried
(a centre theta of (-16, -16, 0) scores within 1 % of (-8, -8, 0): docs/experiments.md,
the fixed-theta table).
"""
import sys
from dataclasses import replace
from multiprocessing import get_context

import numpy as np

from psp_ros.config import config_dir
from psp_ros.experiments.match import Match
from psp_ros.learning import load_learner_config
from psp_ros.teams import build_team
from psp_ros.teams.opponents import OppA

HOURS = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
CYCLES = int(HOURS * 36000)
SEEDS = (11, 12)
BASE = OppA.style.formation
OLD = {"press_cycles": 30, "press_cycles_centre": 8}  # before commit cc6d6c9


def centre_backs(y: float) -> tuple[tuple[float, float], ...]:
    """opp_a's formation with its centre backs y m off the axis (9 in opp_a)."""
    f = list(BASE)
    f[2], f[3] = (BASE[2][0], y), (BASE[3][0], -y)
    return tuple(f)


VARIANTS = {
    "before_cc6d6c9": OLD,
    "opp_a": {"press_cycles": 40, "press_cycles_centre": 4},
    # the wing and centre presses varied from before_cc6d6c9
    "wing40": {**OLD, "press_cycles": 40},
    "pcc4": {**OLD, "press_cycles_centre": 4},
    "wing40_pcc0": {"press_cycles": 40, "press_cycles_centre": 0},
    "opp_a_channel12": {"press_cycles": 40, "press_cycles_centre": 4,
                        "centre_half_width": 12.0},
    # longer presses and closer centre backs, from the same shape
    "cb_press20": {**OLD, "press_cycles_centre": 20},
    "wing_press50": {**OLD, "press_cycles": 50},
    "pcc11": {**OLD, "press_cycles_centre": 11},
    "pcc14": {**OLD, "press_cycles_centre": 14},
    "cb6": {**OLD, "formation": centre_backs(6.0)},
    "cb5": {**OLD, "formation": centre_backs(5.0)},
    "cb4": {**OLD, "formation": centre_backs(4.0)},
    "cb6_pcc11": {**OLD, "formation": centre_backs(6.0), "press_cycles_centre": 11},
}
TEAMS = {"non": None, "uni": (0.0, 0.0, 0.0), "cen": (-8.0, -8.0, 0.0),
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
        learner = load_learner_config(config_dir() / "learning.yaml").held_at(theta, CYCLES)

        def home(rng, learner=learner):
            return build_team("psp", cfg, rng, pool=config_dir() / "plans/pool30",
                              learning=learner)
    return variant, team, seed, Match(home, lambda rng: cls(cfg, rng), cfg, seed).run(
        CYCLES).rate()


if __name__ == "__main__":
    chosen = sys.argv[2:] or list(VARIANTS)
    unknown = sorted(set(chosen) - set(VARIANTS))
    if unknown:
        sys.exit(f"unknown variants {', '.join(unknown)}: known are {', '.join(VARIANTS)}")
    jobs = [(v, t, s) for v in chosen for t in TEAMS for s in SEEDS]
    with get_context("fork").Pool(2) as pool:
        results = pool.map(job, jobs)
    for v in chosen:
        rate = {t: np.mean([r[3] for r in results if r[0] == v and r[1] == t]) for t in TEAMS}
        cells = "  ".join(f"{t} {rate[t]:.2f}" for t in TEAMS)
        gain = rate["cen"] / max(rate["non"], rate["uni"])
        print(f"{v:16s} {cells}  cen/best baseline {gain:.2f}", flush=True)
