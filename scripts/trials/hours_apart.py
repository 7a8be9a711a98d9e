"""In which simulated hours PSP's interval is above both baselines' (docs/experiments.md, Fig. 5).

    python scripts/trials/hours_apart.py docs/results/fig5/curves.csv
    python scripts/trials/hours_apart.py --together docs/results/fig5/curves.csv \
        docs/results/fig5_seeds6_10/curves.csv        # both seed sets as one

For each hour of a fig5 ``curves.csv`` (the windows that end in it, per seed), the mean over
seeds ± the 95 % t interval, as the runner's summary computes "start" and "end"; prints
an x for each hour where psp's lower bound is above the upper bounds of both
random-plans and non-planning, then each method's last hour (the summary's "end").
One hour is what docs/experiments.md's "end" is: this says how much that verdict depends on
which hour ends the run. ``--together`` pools the seeds of all the files given.
"""

import collections
import csv
import math
import sys

import numpy as np

from psp_ros.experiments.stats import mean_ci

BASELINES = ("random-plans", "non-planning")


def hourly(paths: list[str]) -> dict[str, list[list[float]]]:
    """Per method, per run (a seed of one file), the mean of the windows ending in each
    simulated hour."""
    hours: dict[tuple[str, str, str], dict[int, list[float]]] = collections.defaultdict(
        lambda: collections.defaultdict(list))
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                hour = math.ceil(float(row["hours"]) - 1e-9)  # a window's hours is its end
                hours[path, row["method"], row["seed"]][hour].append(
                    float(row["goals_per_100s"]))
    out: dict[str, list[list[float]]] = collections.defaultdict(list)
    for (_, method, _), by_hour in sorted(hours.items()):
        out[method].append([float(np.mean(by_hour[h])) for h in sorted(by_hour)])
    return out


def main(paths: list[str]) -> None:
    seeds = hourly(paths)
    runs = {method: mean_ci(np.array(rates)) for method, rates in seeds.items()}
    low = runs["psp"][0] - runs["psp"][1]
    high = np.max([runs[b][0] + runs[b][1] for b in BASELINES], axis=0)
    marks = ["x" if lo > hi else "." for lo, hi in zip(low, high, strict=True)]
    print(f"{' + '.join(paths)}: psp apart from both baselines in {marks.count('x')} of "
          f"{len(marks)} hours: {''.join(marks)}")
    print("  last hour: " + ", ".join(
        f"{m} {mean[-1]:.2f} ± {half[-1]:.2f} ({len(seeds[m])} seeds)"
        for m, (mean, half) in runs.items()))


if __name__ == "__main__":
    args = sys.argv[1:]
    together = "--together" in args
    files = [a for a in args if a != "--together"] or ["docs/results/fig5/curves.csv"]
    for group in [files] if together else [[f] for f in files]:
        main(group)
