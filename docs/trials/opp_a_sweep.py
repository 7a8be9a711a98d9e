"""What opp_a's pressing does to the worth of a plan choice (session 18).

    python docs/trials/opp_a_sweep.py                      # the variants of commit cc6d6c9
    python docs/trials/opp_a_sweep.py '{"press_cycles": 40, "press_cycles_centre": 4}'

Each variant replaces fields of the present ``OppA.style`` (so each names both press
ranges) and plays, against it, individual skills
(non-planning) and pool30 with theta held at 0 (the uniform choice), the centre
(-8, -8, 0) and the wings (8, 8, 0), 2 simulated hours x seeds 11-12, two matches at a
time. It prints each team's mean goals per 100 s and centre / max(non-planning, uniform),
what a learner that found the centre could gain. About a minute per variant here.
"""

import dataclasses
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

TEAMS = {
    "non-planning": ["--home", "non-planning"],
    "uniform": ["--home", "psp", "--pool", "plans/pool30", "--theta=0,0,0"],
    "centre": ["--home", "psp", "--pool", "plans/pool30", "--theta=-8,-8,0"],
    "wings": ["--home", "psp", "--pool", "plans/pool30", "--theta=8,8,0"],
}
SEEDS = (11, 12)
SECONDS = 7200
# The shape before commit cc6d6c9, and what was tried from it.
VARIANTS = (
    {"press_cycles": 30, "press_cycles_centre": 8},
    {"press_cycles": 40, "press_cycles_centre": 8},
    {"press_cycles": 30, "press_cycles_centre": 14},
    {"press_cycles": 30, "press_cycles_centre": 4},
    {"press_cycles": 30, "press_cycles_centre": 8,  # the centre backs at ±5
     "formation": [[-50, 0], [-38, 25], [-40, 5], [-40, -5], [-38, -25], [-26, 28],
                   [-24, 18], [-24, -18], [-26, -28], [-8, 24], [-8, -24]]},
    {"press_cycles": 40, "press_cycles_centre": 0},
    {"press_cycles": 40, "press_cycles_centre": 4},
    {"press_cycles": 40, "press_cycles_centre": 4, "centre_half_width": 12.0},
)


def play_one(variant: str, args: list[str]) -> None:
    """In a child process: patch opp_a's style, then play one match through the CLI."""
    from psp_ros.cli.main import main
    from psp_ros.teams.opponents import OppA

    fields = json.loads(variant)
    if "formation" in fields:
        fields["formation"] = tuple(map(tuple, fields["formation"]))
    OppA.style = dataclasses.replace(OppA.style, **fields)
    sys.exit(main(["match", *args]))


def rate(variant: dict, team: str, seed: int) -> float:
    args = [*TEAMS[team], "--away", "opp_a", "--seconds", str(SECONDS), "--seed", str(seed),
            "--window", str(SECONDS), "--quiet"]
    out = subprocess.run([sys.executable, __file__, "--one", json.dumps(variant), *args],
                         capture_output=True, text=True, check=True).stdout
    line = next(x for x in out.splitlines() if x.startswith("goals per 100 s:"))
    return float(line.split()[5].rstrip(","))


def sweep(variant: dict) -> None:
    jobs = [(team, seed) for team in TEAMS for seed in SEEDS]
    with ThreadPoolExecutor(2) as pool:
        rates = list(pool.map(lambda job: rate(variant, *job), jobs))
    mean = {t: sum(r for (tt, _), r in zip(jobs, rates, strict=True) if tt == t) / len(SEEDS)
            for t in TEAMS}
    gain = mean["centre"] / max(mean["non-planning"], mean["uniform"])
    print(json.dumps(variant), "  ".join(f"{t} {m:.2f}" for t, m in mean.items()),
          f"  centre/best baseline {gain:.2f}", flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--one":
        play_one(sys.argv[2], sys.argv[3:])
    for v in [json.loads(a) for a in sys.argv[1:]] or VARIANTS:
        sweep(v)
