"""``psp-ros plan-values``: what the plan choice is worth against an opponent.

Counterfactual branching at the decisions of planning without learning (see
psp_ros/experiments/plan_values.py). Writes ``samples.csv`` (one row per decision and
active plan), ``summary.json`` and ``advantages.png`` to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import multiprocessing as mp
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from psp_ros.args import (
    given_path,
    nonneg_float,
    positive_float,
    positive_int,
    seed,
    user_path,
)
from psp_ros.config import plural, repeated
from psp_ros.experiments import plan_values as pv
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.teams import make_team

#: Decisions per parallel task: each task replays its seed's match up to its first one.
CHUNK = 10

#: Decision samples the summary needs at least (``pv.summarise``: two halves).
MIN_SAMPLES = 2


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plan-values", help="what the plan choice is worth against an opponent",
        description="At decisions of planning without learning that have a choice, copy "
                    "the match once per active plan, force that plan, and count our goals "
                    "in the next --horizon seconds. Prints the uniform choice's value, the "
                    "best fixed theta (chosen on half the decisions, scored on the other), "
                    "and each plan's advantage.")
    p.add_argument("--opponent", default="opp_b",
                   help="the right team (default opp_b), any registered team")
    p.add_argument("--pool", type=given_path, default=Path("plans/pool45"),
                   help="plan pool, relative to config/ or a path (default plans/pool45)")
    p.add_argument("--decisions", type=positive_int, default=120,
                   help="decisions with a choice per seed (default 120)")
    p.add_argument("--seeds", type=seed, nargs="+", default=[21, 22],
                   help="match seeds (default 21 22)")
    p.add_argument("--horizon", type=positive_float, default=20.0,
                   help="simulated seconds counted after each choice (default 20)")
    p.add_argument("--warmup", type=nonneg_float, default=60.0,
                   help="simulated seconds before the first sampled decision (default 60)")
    p.add_argument("--jobs", type=positive_int, help="parallel processes (default: cores)")
    p.add_argument("--out", type=given_path, help="output folder (default "
                   "results/plan_values_<opponent>)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _pool_path(pool: Path) -> Path:
    path = user_path(pool)
    if not path.exists():
        raise FileNotFoundError(f"no plan pool {str(pool)!r} (looked in . and config/)")
    return path.resolve()


def _task(opponent: str, pool: Path, config: SimConfig, seed_: int, cycles: list[int],
          horizon: int) -> list[pv.DecisionSample]:
    return pv.branch_values(opponent, pool, config, seed_, cycles, horizon)


def samples_problem(decisions: int, seeds: list[int]) -> str | None:
    """Why ``--decisions`` and ``--seeds`` give too few decisions for the summary (None:
    enough): the held-out gains choose on half of them and score on the other half."""
    total = decisions * len(seeds)
    if total >= MIN_SAMPLES:
        return None
    return (f"--decisions {decisions} with {plural(len(seeds), 'seed')} gives "
            f"{plural(total, 'decision')}, and the held-out gains need at least "
            f"{MIN_SAMPLES} (chosen on one half, scored on the other): use --decisions "
            f"{-(-MIN_SAMPLES // len(seeds))} or more, or more --seeds")


def run(args: argparse.Namespace) -> int:
    twice = repeated(args.seeds)
    if twice:  # the same match twice would count its decisions twice
        raise ValueError(f"--seeds: {', '.join(map(str, twice))} given twice; the seeds "
                         f"must be distinct")
    problem = samples_problem(args.decisions, args.seeds)
    if problem:
        raise ValueError(problem)
    cfg = load_sim_config()
    make_team(args.opponent, cfg, np.random.default_rng(0))  # unknown names: listed
    pool = _pool_path(args.pool)
    horizon, warmup = round(args.horizon * 10), round(args.warmup * 10)
    out = args.out or Path("results") / f"plan_values_{args.opponent}"
    print(f"plan-values: {args.opponent}, pool {pool.name}, seeds {args.seeds}, "
          f"{plural(args.decisions, 'decision')} each, horizon {args.horizon:g} s -> {out}/")
    tasks: list[tuple[int, list[int]]] = []
    for s in args.seeds:
        cycles = pv.choice_cycles(args.opponent, pool, cfg, s, args.decisions, warmup)
        if len(cycles) < args.decisions:
            print(f"  seed {s}: only {plural(len(cycles), 'decision')} with a choice",
                  file=sys.stderr)
        tasks += [(s, cycles[i:i + CHUNK]) for i in range(0, len(cycles), CHUNK)]
    total = sum(len(c) for _, c in tasks)
    if total < MIN_SAMPLES:  # before the branching, which takes most of the time
        raise ValueError(f"the matches had only {plural(total, 'decision')} with a choice "
                         f"and the summary needs {MIN_SAMPLES}: use more --seeds")
    jobs = max(1, min(args.jobs or os.cpu_count() or 1, len(tasks)))
    results: dict[tuple[int, int], list[pv.DecisionSample]] = {}
    with tqdm(total=total, unit="decision", file=sys.stderr, disable=args.quiet or None,
              desc="plan-values") as bar, \
            ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn")) as ex:
        futures = {ex.submit(_task, args.opponent, pool, cfg, s, c, horizon): (s, c[0])
                   for s, c in tasks}
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
            bar.update(len(results[futures[fut]]))
    samples = [x for key in sorted(results) for x in results[key]]
    summary = pv.summarise(samples)
    summary.update(opponent=args.opponent, pool=pool.name, seeds=list(args.seeds),
                   decisions_per_seed=args.decisions, horizon_s=args.horizon,
                   warmup_s=args.warmup)
    write(out, samples, summary)
    print(pv.format_summary(summary, horizon))
    print(f"wrote {out}/samples.csv, summary.json, advantages.png")
    return 0


def write(out: Path, samples: list[pv.DecisionSample], summary: dict[str, Any]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    rows = pv.sample_rows(samples)
    with open(out / "samples.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(summary, out / "advantages.png")


def plot(summary: dict[str, Any], path: Path, min_n: int = pv.MIN_PLAN_SAMPLES) -> None:
    """Each plan's advantage with its 95 % interval, and the held-out theta gain."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    items = [(k, v) for k, v in summary["plans"].items() if v["n"] >= min_n][::-1]
    h = summary["held_out_gain"]
    names = [f"{k} (n={v['n']})" for k, v in items] + ["best fixed theta, held out"]
    means = [v["mean"] for _, v in items] + [h["mean"]]
    cis = [v["ci95"] for _, v in items] + [h["ci95"]]
    fig, ax = plt.subplots(figsize=(8, 0.28 * len(names) + 1.6))
    colors = ["tab:blue"] * len(items) + ["tab:red"]
    ax.barh(range(len(names)), means, xerr=cis, color=colors, alpha=0.8, capsize=2)
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.axvline(0.0, color="black", lw=0.8)
    ax.set_xlabel(f"goals in {summary['horizon_s']:g} s after the choice, minus the "
                  f"uniform choice's {summary['uniform']['mean']:.2f}")
    ax.set_title(f"Plan choice against {summary['opponent']} ({summary['pool']}, "
                 f"{summary['decisions']} decisions)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
