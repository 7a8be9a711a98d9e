"""One Markdown page with every experiment's figure and the results table, and the
plan-value measurements (``psp-ros plan-values``) found beside them."""

from __future__ import annotations

import json
import os
import shlex
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from psp_ros.config import ConfigError, config_dir, plural
from psp_ros.experiments.spec import DEFAULT_PLAYERS_PER_PROCESS, load_spec, spec_argument
from psp_ros.experiments.stats import hours_text


def command_line(spec: str, options: dict, mode: str = "headless") -> str:
    """``psp-ros experiment SPEC`` with the options a run was given (``invocation``'s
    ``options``: hours, seeds, window_minutes, out, players_per_process; None: not
    given)."""
    parts = ["psp-ros experiment", spec]
    if options.get("hours") is not None:
        parts.append(f"--hours {float(options['hours']):g}")
    if options.get("seeds") is not None:
        parts.append(f"--seeds {int(options['seeds'])}")
    if options.get("window_minutes") is not None:
        parts.append(f"--window-minutes {float(options['window_minutes']):g}")
    if options.get("out") is not None:  # a policy_from chain reads its sources beside it
        parts.append(f"--out {shlex.quote(str(options['out']))}")
    if mode == "distributed":
        parts.append("--mode distributed")
        players = options.get("players_per_process")
        if players is not None and int(players) != DEFAULT_PLAYERS_PER_PROCESS:
            parts.append(f"--players-per-process {int(players)}")
    return " ".join(parts)


def reproduce_command(exp: dict, folder: Path | None = None) -> str | None:
    """The command that made ``exp`` (a summary.json, found in ``folder``), or None when
    the results do not say which spec it ran.

    ``psp-ros experiment`` records its spec file, mode and options in the summary
    (``invocation``). A summary written before that names only the experiment: its spec
    is then config/experiments/<name>.yaml if there is one, with ``--hours``, ``--seeds``
    and ``--window-minutes`` where the run differs from it, and ``--mode distributed``
    when ``folder/distributed/`` holds a run folder for every run of the summary.
    """
    invocation = exp.get("invocation")
    if isinstance(invocation, dict) and isinstance(invocation.get("spec"), str):
        return command_line(spec_argument(invocation["spec"]),
                            invocation.get("options") or {},
                            invocation.get("mode", "headless"))
    bundled = config_dir() / "experiments" / f"{exp['experiment']}.yaml"
    if not bundled.is_file():
        return None
    options: dict = {}
    try:
        spec = load_spec(bundled)
    except (ConfigError, OSError, ValueError):
        spec = None
    if spec is not None:
        if "hours" in exp and float(exp["hours"]) != spec.hours:
            options["hours"] = exp["hours"]
        seeds = list(exp.get("seeds", spec.seeds))
        if seeds != list(spec.seeds):
            options["seeds"] = len(seeds)
        if "window_minutes" in exp and float(exp["window_minutes"]) != spec.window_minutes:
            options["window_minutes"] = exp["window_minutes"]
    return command_line(spec_argument(bundled), options,
                        "distributed" if _ran_distributed(exp, folder) else "headless")


def _ran_distributed(exp: dict, folder: Path | None) -> bool:
    """Whether ``folder/distributed/`` holds the run folder of every run of ``exp``."""
    if folder is None or not exp.get("methods") or not exp.get("seeds"):
        return False
    runs = folder / "distributed"
    return all((runs / f"{name}_seed{seed}").is_dir()
               for name in exp["methods"] for seed in exp["seeds"])


def _mean(value: float, ci95: float, seeds: int, more: str = "") -> str:
    """``3.33 ± 0.41`` (and ``more`` in brackets); one seed has no interval: ``3.33 (1
    seed)``."""
    if seeds == 1:
        return f"{value:.2f} ({more + ', ' if more else ''}1 seed)"
    return f"{value:.2f} ± {ci95:.2f}" + (f" ({more})" if more else "")


def _row(exp: dict, name: str, m: dict, folder: Path | None = None) -> str:
    hours = "-" if m["hours_to_90"] is None else f"{m['hours_to_90']:g}"
    theta = "" if "theta" not in m else "[" + ", ".join(f"{w:+.2f}" for w in m["theta"]) + "]"
    paper = exp.get("paper", {}).get(name, "")
    seeds = int(m.get("seeds", len(exp.get("seeds", []))))
    span = f"first {hours_text(m['span_hours'])}" if m.get("short_run") else ""
    start = _mean(m["start"], m["start_ci95"], seeds, span)
    end = _mean(m["end"], m["end_ci95"], seeds,
                f"last {hours_text(m['span_hours'])}" if span else "")
    final = ("-" if "final" not in m  # summaries written before the field existed
             else _mean(m["final"], m["final_ci95"], seeds, hours_text(m["final_hours"])))
    command = reproduce_command(exp, folder)
    reproduce = (f"`{command}`" if command is not None else
                 f"spec not recorded (no config/experiments/{exp['experiment']}.yaml)")
    return (f"| {exp['experiment']} | {name} | {paper} | {start} | {end} "
            f"| {final} | {hours} | {theta} | {reproduce} |")


def results_table(summaries: list[dict], folders: list[Path] | None = None) -> str:
    """The results table: one row per method of each summary (found in ``folders``, in
    the same order, when given: see ``reproduce_command``)."""
    lines = ["| figure | method | paper | start (first h) ± 95% CI | end (last h) ± 95% CI "
             "| last quarter ± 95% CI | h to 90% | theta | reproduce |",
             "|---|---|---|---|---|---|---|---|---|"]
    for i, exp in enumerate(summaries):
        folder = folders[i] if folders is not None else None
        for name, m in exp["methods"].items():
            lines.append(_row(exp, name, m, folder))
    return "\n".join(lines)


def _pct(x: dict) -> str:
    rel = x.get("relative")
    return f"{x['mean']:+.3f} ± {x['ci95']:.3f}" + ("" if rel is None else f" ({rel:+.0%})")


def plan_values_table(summaries: list[dict]) -> str:
    """One row per plan-values run: the uniform choice's value and the held-out gains."""
    lines = ["| opponent | pool | decisions | horizon | uniform choice | best fixed theta "
             "| its gain, held out | best plan by advantage, held out | reproduce |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s in summaries:
        theta = "(" + ", ".join(f"{w:+g}" for w in s["best_theta"]) + ")"
        seeds = " ".join(str(x) for x in s["seeds"])
        per_seed = s.get("decisions_per_seed")
        decisions = "" if per_seed is None else f" --decisions {per_seed}"
        lines.append(
            f"| {s['opponent']} | {s['pool']} | {s['decisions']} | {s['horizon_s']:g} s "
            f"| {s['uniform']['mean']:.3f} ± {s['uniform']['ci95']:.3f} | {theta} "
            f"| {_pct(s['held_out_gain'])} | {_pct(s['plan_preference_held_out_gain'])} "
            f"| `psp-ros plan-values --opponent {s['opponent']} --pool plans/{s['pool']} "
            f"--seeds {seeds}{decisions} --horizon {s['horizon_s']:g}` |")
    return "\n".join(lines)


def _read_summary(path: Path) -> dict[str, Any]:
    """A summary.json's object; ConfigError naming the file if it is not one."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{path}: not readable as JSON ({' '.join(str(exc).split())}); "
                          f"run its spec again, or move it out of the way") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a JSON {type(data).__name__}, not a summary; run its "
                          f"spec again, or move it out of the way")
    return data


def _check_summary(path: Path, kind: str, build: Callable[[], object]) -> None:
    """Build ``path``'s part of the page now, so that a summary that was edited or cut
    is one error naming its file (not a traceback, nor a page without it)."""
    try:
        build()
    except KeyError as exc:
        why = f"no {exc.args[0]!r}"
    except (TypeError, AttributeError, ValueError, IndexError) as exc:
        why = f"a value of the wrong kind: {exc}"
    else:
        return
    raise ConfigError(f"{path}: not the summary a psp-ros {kind} run writes ({why}); run "
                      f"its spec again, or move it out of the way")


def _section(folder: Path, s: dict[str, Any], out: Path) -> list[str]:
    """An experiment's section of the page: its title, plot and what it ran."""
    rel = os.path.relpath(folder / f"{s['experiment']}.png", out.parent)
    return [f"## {s['title']}", "", f"![{s['experiment']}]({rel})", "",
            f"{plural(len(s['seeds']), 'seed')} x {hours_text(s['hours'])} against "
            f"{s['opponent']}.", ""]


def write_report(results: Path, out: Path | None = None) -> Path:
    """Collect results/*/summary.json into results/report.md (figures linked relatively).

    Experiment summaries give the results table and one section per figure;
    plan-values summaries (they hold ``held_out_gain``) a table of their own. ``results``
    may also be one experiment's own folder (its ``--out``): the page is then about it.
    """
    experiments, values = [], []
    out = out or results / "report.md"
    own = [results / "summary.json"] if (results / "summary.json").is_file() else []
    for path in own + sorted(results.glob("*/summary.json")):
        data = _read_summary(path)
        if "held_out_gain" in data:
            _check_summary(path, "plan-values", lambda d=data: plan_values_table([d]))
            values.append((path.parent, data))
        elif "experiment" in data:
            _check_summary(path, "experiment", lambda d=data, p=path: (
                results_table([d], [p.parent]), _section(p.parent, d, out)))
            experiments.append((path.parent, data))
        else:  # e.g. a launched match's summary.json, in a folder beside the results
            print(f"psp-ros report: warning: {path} left out: not an experiment's or a "
                  f"plan-values run's summary", file=sys.stderr)
    if not experiments and not values:
        raise ConfigError(f"{results}: no summary.json in it or in its sub-folders; run "
                          f"'psp-ros experiment' first")
    parts = ["# PSP experiments", "",
             "Goals per 100 simulated seconds, mean over seeds with 95% confidence "
             "intervals; windows as in each spec. Generated by `psp-ros report`.", ""]
    if experiments:
        parts += [results_table([s for _, s in experiments], [f for f, _ in experiments]),
                  ""]
    for folder, s in experiments:
        parts += _section(folder, s, out)
    if values:
        parts += ["## What the plan choice is worth", "",
                  "Our goals in the horizon after a decision with a choice, from copies of "
                  "the match forced to each active plan (`psp-ros plan-values`); gains are "
                  "over the uniform choice, chosen on half of the decisions and scored on "
                  "the other half.", "", plan_values_table([s for _, s in values]), ""]
        for folder, s in values:
            rel = os.path.relpath(folder / "advantages.png", out.parent)
            parts += [f"![plan values against {s['opponent']}]({rel})", ""]
    out.write_text("\n".join(parts))
    return out
