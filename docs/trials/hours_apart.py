"""In which simulated hours PSP's interval is above both baselines' (session 18).

    python docs/trials/hours_apart.py docs/results/fig5/curves.csv

For each hour of a fig5 ``curves.csv`` (four 15-minute windows per seed), the mean over
seeds ± the 95 % t interval, as the runner's summary computes "start" and "end"; prints
an x for each hour where psp's lower bound is above the upper bounds of both
random-plans and non-planning. One hour is what the README's "end" is: this says how
much that verdict depends on which hour ends the run.
"""

import collections
import csv
import sys

import numpy as np

from psp_ros.experiments.stats import mean_ci

BASELINES = ("random-plans", "non-planning")


def hourly(path: str) -> dict[str, list[list[float]]]:
    """Per method, per seed, the hourly means of the 15-minute windows."""
    windows: dict[tuple[str, str], list[float]] = collections.defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            windows[row["method"], row["seed"]].append(float(row["goals_per_100s"]))
    out: dict[str, list[list[float]]] = collections.defaultdict(list)
    for (method, _), rates in sorted(windows.items()):
        out[method].append([sum(rates[i:i + 4]) / 4 for i in range(0, len(rates), 4)])
    return out


def main(path: str) -> None:
    runs = {method: mean_ci(np.array(seeds)) for method, seeds in hourly(path).items()}
    low = runs["psp"][0] - runs["psp"][1]
    high = np.max([runs[b][0] + runs[b][1] for b in BASELINES], axis=0)
    marks = ["x" if lo > hi else "." for lo, hi in zip(low, high, strict=True)]
    print(f"{path}: psp apart from both baselines in {marks.count('x')} of {len(marks)} "
          f"hours: {''.join(marks)}")


if __name__ == "__main__":
    for p in sys.argv[1:] or ["docs/results/fig5/curves.csv"]:
        main(p)
