"""Curves, confidence intervals, the summary and the figure of an experiment.

Per window, a method's rate is the mean over its seeds with a 95 % confidence
interval from Student's t (n - 1 degrees of freedom). The summary reads, per method:
``start`` and ``end`` as the mean rate of the first and the last simulated hour (per
seed, then averaged, with the CI of that average), ``final`` the same over the last
quarter of the run (5 of 20 hours: an hour holds about a twentieth of a run's goals, so
``end`` is noisy, and ``final`` is the steadier figure for "where the run ended"; it is
reported beside ``end``, not instead of it), the ``rise`` between start and end, the
``fluctuation`` (standard deviation of the window rates within a run, averaged over
seeds), and ``hours_to_90`` as the first time the hour-smoothed mean curve reaches 90 %
of ``end``. A run of fewer than two hours' windows takes its first and last half for
``start`` and ``end`` (``short_run``; ``span_hours`` says how long they are), so that
they share no window unless the run has only one.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from psp_ros.experiments.runner import RunResult
from psp_ros.experiments.spec import ExperimentSpec

# Two-sided 95 % quantiles of Student's t for 1..30 degrees of freedom; 1.96 beyond.
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201,
         2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
         2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


def t975(df: int) -> float:
    if df < 1:
        return math.nan
    return _T975[df - 1] if df <= len(_T975) else 1.96


def mean_ci(values: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Mean and half-width of the 95 % CI along ``axis`` (half-width 0 for one value)."""
    values = np.asarray(values, dtype=float)
    n = values.shape[axis]
    mean = values.mean(axis=axis)
    if n < 2:
        return mean, np.zeros_like(mean)
    half = t975(n - 1) * values.std(axis=axis, ddof=1) / math.sqrt(n)
    return mean, half


@dataclass(slots=True)
class MethodCurve:
    method: str
    hours: np.ndarray  # end of each window
    rates: np.ndarray  # (seeds, windows)
    mean: np.ndarray
    half: np.ndarray
    thetas: np.ndarray | None  # (seeds, 3) for psp


def curves(spec: ExperimentSpec, results: dict[str, RunResult]) -> list[MethodCurve]:
    out = []
    for m in spec.methods:
        runs = [results[f"{m.name}_seed{s}"] for s in spec.seeds if f"{m.name}_seed{s}" in results]
        if not runs:
            continue
        rates = np.array([r.rates for r in runs], dtype=float)
        hours = (np.arange(rates.shape[1]) + 1) * spec.window_cycles / 36000
        mean, half = mean_ci(rates)
        thetas = np.array([r.theta for r in runs]) if runs[0].theta is not None else None
        out.append(MethodCurve(m.name, hours, rates, mean, half, thetas))
    return out


def summarise(spec: ExperimentSpec, cs: list[MethodCurve]) -> dict[str, Any]:
    per_hour = max(1, round(36000 / spec.window_cycles))
    methods = {}
    for c in cs:
        k = min(per_hour, max(1, c.rates.shape[1] // 2))  # start and end share no window
        short = k < per_hour
        start_mean, start_half = mean_ci(c.rates[:, :k].mean(axis=1))
        end_mean, end_half = mean_ci(c.rates[:, -k:].mean(axis=1))
        q = max(1, c.rates.shape[1] // 4)
        final_mean, final_half = mean_ci(c.rates[:, -q:].mean(axis=1))
        run_mean, run_half = mean_ci(c.rates.mean(axis=1))  # each run's windows, then seeds
        smooth = np.convolve(c.mean, np.ones(k) / k, mode="valid")
        reach = np.flatnonzero(smooth >= 0.9 * float(end_mean))
        seeds = int(c.rates.shape[0])
        ci = partial(_stored_ci, seeds)
        entry: dict[str, Any] = {
            "seeds": seeds,
            "mean": round(float(run_mean), 3), "mean_ci95": ci(run_half),
            "start": round(float(start_mean), 3), "start_ci95": ci(start_half),
            "end": round(float(end_mean), 3), "end_ci95": ci(end_half),
            "final": round(float(final_mean), 3), "final_ci95": ci(final_half),
            "final_hours": round(float(q * spec.window_cycles / 36000), 4),
            "short_run": short,
            "span_hours": round(float(k * spec.window_cycles / 36000), 4),
            "rise": round(float(end_mean - start_mean), 3),
            "fluctuation": round(float(c.rates.std(axis=1).mean()), 3),
            "hours_to_90": None if reach.size == 0 else round(float(c.hours[reach[0] + k - 1]), 2),
        }
        if c.thetas is not None:
            mean, half = mean_ci(c.thetas)
            entry["theta"] = [round(float(w), 4) for w in mean]
            entry["theta_ci95"] = [ci(w, 4) for w in half]
        methods[c.method] = entry
    return {"experiment": spec.name, "title": spec.title, "opponent": spec.opponent,
            "units": {"rates": "goals per 100 simulated s",
                      "hours": "simulated hours (a window's: its end)"},
            "hours": spec.hours, "window_minutes": spec.window_minutes,
            "seeds": list(spec.seeds), "methods": methods, "paper": spec.paper}


def has_interval(seeds: int) -> bool:
    """Whether a mean over ``seeds`` runs has a confidence interval (one seed has none)."""
    return seeds >= 2


def _stored_ci(seeds: int, half: Any, digits: int = 3) -> float | None:
    """A CI half-width as summary.json stores it; None for one seed (no interval)."""
    return round(float(half), digits) if has_interval(seeds) else None


def hours_text(hours: float) -> str:
    """A span of simulated time as people say it: ``5 h``, ``1.5 h``, ``50 min``."""
    if hours >= 1 or hours == 0:
        return f"{hours:g} h"
    return f"{hours * 60:.3g} min"


def write_outputs(spec: ExperimentSpec, results: dict[str, RunResult], out: Path,
                  invocation: dict[str, Any] | None = None) -> dict[str, Any]:
    """curves.csv (every seed), curves_mean.csv (mean and CI), summary.json, <name>.png.

    ``invocation``: how the command was run (spec file, mode, options), kept in
    summary.json for ``psp-ros report``'s reproduce column."""
    cs = curves(spec, results)
    with (out / "curves.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "seed", "window", "hours", "goals_per_100s"])
        for c in cs:
            for seed, row in zip(spec.seeds, c.rates, strict=False):
                for k, (h, r) in enumerate(zip(c.hours, row, strict=True)):
                    w.writerow([c.method, seed, k, f"{h:.4f}", f"{r:.4f}"])
    with (out / "curves_mean.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "window", "hours", "mean", "ci95_low", "ci95_high", "seeds"])
        for c in cs:
            interval = has_interval(c.rates.shape[0])  # else empty cells (NaN)
            for k, h in enumerate(c.hours):
                low, high = (f"{c.mean[k] - c.half[k]:.4f}", f"{c.mean[k] + c.half[k]:.4f}"
                             ) if interval else ("", "")
                w.writerow([c.method, k, f"{h:.4f}", f"{c.mean[k]:.4f}", low, high,
                            c.rates.shape[0]])
    summary = summarise(spec, cs)
    if invocation is not None:
        summary["invocation"] = invocation
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    plot(spec, cs, out / f"{spec.name}.png")
    return summary


def plot(spec: ExperimentSpec, cs: list[MethodCurve], path: Path) -> Path:
    """The paper's style: hours on x, goals per 100 s on y, one line and band per method."""
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for c in cs:
        label = f"{c.method} (n={c.rates.shape[0]})"
        if len(c.hours) == 1:  # a line and a band of one point draw nothing: a dot, a bar
            yerr = c.half if has_interval(c.rates.shape[0]) else None
            ax.errorbar(c.hours, c.mean, yerr=yerr, fmt="o", capsize=4, label=label)
            continue
        (line,) = ax.plot(c.hours, c.mean, lw=1.8, label=label)
        ax.fill_between(c.hours, c.mean - c.half, c.mean + c.half, color=line.get_color(),
                        alpha=0.2, lw=0)
    ax.set_xlabel("simulated hours")
    ax.set_ylabel("goals per 100 s")
    ax.set_title(spec.title, fontsize=10)
    ax.set_xlim(0, max(spec.hours, 1e-9))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=9)
    fig.text(0.99, 0.01, f"mean of {len(spec.seeds)} seeds, 95% CI; "
             f"windows of {spec.window_minutes:g} min", ha="right", fontsize=7, alpha=0.7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
