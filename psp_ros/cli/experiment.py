"""``psp-ros experiment SPEC``: run a figure's experiment; ``psp-ros report DIR``: one page."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TextIO

from tqdm import tqdm

from psp_ros.args import given_path, output_file, positive_float, positive_int
from psp_ros.config import ConfigError, plural
from psp_ros.experiments.report import write_report
from psp_ros.experiments.runner import (
    RunResult,
    plan_runs,
    run_experiment,
    start_policy,
)
from psp_ros.experiments.spec import (
    DEFAULT_PLAYERS_PER_PROCESS,
    SHORT_RUN_WINDOWS,
    ExperimentSpec,
    Method,
    known_specs,
    load_spec,
    spec_path,
)
from psp_ros.experiments.stats import hours_text, write_outputs
from psp_ros.learning.checkpoint import saved_steps
from psp_ros.learning.config import theta_stays_note as learning_theta_stays_note
from psp_ros.learning.config import theta_updates
from psp_ros.plans.errors import PlanError
from psp_ros.sim.state import CYCLES_PER_SECOND


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "experiment", help="run an experiment spec (a figure of the paper)",
        description="Run every method x seed of a spec headless, in parallel, resumable "
                    "(or, with --mode distributed, one ROS 2 lockstep match after another). "
                    "Writes curves.csv, curves_mean.csv, summary.json and a PNG.")
    p.add_argument("spec", help="spec YAML, or a name in config/experiments "
                                f"({', '.join(known_specs())})")
    p.add_argument("--out", type=given_path, help="output folder (default results/<name>)")
    p.add_argument("--jobs", type=positive_int, help="parallel runs (default: cores)")
    p.add_argument("--hours", type=positive_float, help="override simulated hours per run")
    p.add_argument("--seeds", type=positive_int, help="use only the first N seeds")
    p.add_argument("--window-minutes", type=positive_float, help="override the window")
    p.add_argument("--mode", choices=("headless", "distributed"), default="headless",
                   help="headless (default: fast, in parallel) or distributed: each run is "
                        "a lockstep match of referee, player and opponent nodes (the same "
                        "match, far slower: use a short budget)")
    p.add_argument("--players-per-process", type=int, choices=(1, 11),
                   default=DEFAULT_PLAYERS_PER_PROCESS,
                   help="distributed: 11 (default) player nodes in one process, or 1 "
                        "process per player")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    r = sub.add_parser("report", help="one Markdown page with every figure and the table")
    r.add_argument("results", type=given_path, nargs="?", default=Path("results"),
                   help="folder holding one sub-folder per experiment (default results/)")
    r.add_argument("--out", type=output_file(),
                   help="page to write (default RESULTS/report.md)")
    r.set_defaults(func=report)


def fitted_window(spec_window: float, hours: float | None,
                  window: float | None) -> tuple[float | None, str | None]:
    """The window to use, and a note, when ``--hours`` alone leaves a run fewer than two
    of the spec's averaging windows (a curve of one point, or none): a quarter of the
    run, so the curve still has 4 points."""
    if hours is None or window is not None or 2 * spec_window <= hours * 60:
        return window, None
    fitted = hours * 60 / SHORT_RUN_WINDOWS
    what = "shorter than" if spec_window > hours * 60 else "less than twice"
    return fitted, (f"runs of {hours * 60:g} simulated min are {what} the spec's "
                    f"{spec_window:g}-min window: averaging over {fitted:g} min "
                    f"(--window-minutes to choose)")


def theta_stays_note(spec: ExperimentSpec, runs: Iterable[tuple[Method, int]],
                     results_root: Path) -> str | None:
    """A note when the ``runs`` (method, seed) to play include psp runs too short for
    the learner to update theta even once, counting its steps as the learner does: a
    method that starts from a legacy policy (``policy_from``, found under
    ``results_root``) counts on from the policy's steps, so a run that alone would be
    too short may still update theta (``theta_updates``)."""
    learner = spec.learner_config()
    stuck: dict[str, int] = {}  # method: the steps its policy had taken before
    for method, seed in runs:
        if method.team != "psp":
            continue
        policy = start_policy(method, seed, results_root)
        before = 0 if policy is None else saved_steps(policy)
        if theta_updates(learner, spec.cycles, before) == 0:
            stuck.setdefault(method.name, before)
    if not stuck:
        return None
    before = next(iter(stuck.values()))
    note = learning_theta_stays_note(learner, spec.cycles, before, what="a run")
    return f"{'methods' if len(stuck) > 1 else 'method'} {', '.join(stuck)}: {note}"


def tail_note(spec: ExperimentSpec) -> str | None:
    """A note when the window does not divide a run: its last cycles are in no window."""
    tail = spec.cycles % spec.window_cycles
    if not tail:
        return None
    return (f"{spec.window_minutes:g}-min windows do not divide runs of {spec.hours * 60:g} "
            f"simulated min: the last {tail / CYCLES_PER_SECOND / 60:g} min of each run are "
            f"in no window "
            f"(--window-minutes to choose one that divides it)")


def window_option_problem(window: float | None, hours: float | None,
                          spec: ExperimentSpec, spec_file: Path) -> str | None:
    """What is wrong with ``--window-minutes`` given explicitly: longer than a run (of
    ``--hours``, else of the spec's hours). None when it fits or is not given."""
    run_hours = spec.hours if hours is None else hours
    if window is None or window <= run_hours * 60:
        return None
    source = "--hours" if hours is not None else f"{spec_file.name}'s hours"
    return (f"--window-minutes {window:g} is longer than a run ({source} {run_hours:g} = "
            f"{run_hours * 60:g} simulated min): use at most {run_hours * 60:g} "
            f"({run_hours * 60 / SHORT_RUN_WINDOWS:g} gives the curve {SHORT_RUN_WINDOWS} "
            f"points), or leave it out "
            + ("to get that" if hours is not None
               else f"for the spec's {spec.window_minutes:g}"))


def invocation(spec_file: Path, args: argparse.Namespace) -> dict:
    """What summary.json records of the command (``psp-ros report`` gives it back): the
    spec file, the mode and the options as given (None: not given)."""
    options = {"hours": args.hours, "seeds": args.seeds, "window_minutes": args.window_minutes,
               "out": None if args.out is None else str(args.out)}
    if args.mode == "distributed":
        options["players_per_process"] = args.players_per_process
    return {"spec": str(spec_file.resolve()), "mode": args.mode, "options": options}


class ProgressLines:
    """Progress as a line at every tenth of the cycles, or a minute after the last line:
    the bar's place when it is not drawn. The time left is reckoned from the cycles
    played in this call (runs reused or resumed count as done from the start)."""

    def __init__(self, name: str, stream: TextIO, every_s: float = 60.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.name, self.stream, self.every_s, self.clock = name, stream, every_s, clock
        self.done = 0
        self.base: int | None = None  # cycles done before this call played any
        self.started = self.last = clock()
        self.next_tenth = 1

    def update(self, n: int, total: int) -> None:
        if self.base is None:
            self.base, self.done = n, n
            self.next_tenth = n * 10 // max(total, 1) + 1
            return
        self.done += n
        now = self.clock()
        tenth = self.done * 10 // max(total, 1)
        if tenth < self.next_tenth and now - self.last < self.every_s:
            return
        self.next_tenth = tenth + 1
        self.last = now
        played, left = self.done - self.base, total - self.done
        eta = "" if played <= 0 or now <= self.started else \
            f", about {_minutes((now - self.started) * left / played)} left"
        print(f"{self.name}: {100 * self.done // max(total, 1)} % ({self.done:,} of "
              f"{total:,} cycles), {_minutes(now - self.started)} so far{eta}",
              file=self.stream, flush=True)


def _minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.1f} min"


def run(args: argparse.Namespace) -> int:
    spec_file = spec_path(args.spec)
    base = load_spec(spec_file)
    problem = window_option_problem(args.window_minutes, args.hours, base, spec_file)
    if problem:
        raise ConfigError(problem)
    if args.seeds is not None and args.seeds > len(base.seeds):
        raise ConfigError(f"--seeds {args.seeds}: {spec_file} lists "
                          f"{plural(len(base.seeds), 'seed')} "
                          f"({', '.join(map(str, base.seeds))}); --seeds takes the first N "
                          f"of them: add seeds to its seeds: list to run more")
    window, note = fitted_window(base.window_minutes, args.hours, args.window_minutes)
    spec = base.scaled(args.hours, args.seeds, window)
    out = args.out or Path("results") / spec.name
    try:  # the opponent, the pools and the start policies, before anything is printed
        _, _, todo = plan_runs(spec, out)
    except (ConfigError, PlanError) as exc:  # a plan pool's errors name their files
        raise ConfigError(f"{spec_file}: {exc}") from None
    if note:
        print(f"note: {note}", file=sys.stderr)
    for extra in (tail_note(spec), theta_stays_note(spec, todo, out.parent)):
        if extra:
            print(f"note: {extra}", file=sys.stderr, flush=True)
    runs = len(spec.methods) * len(spec.seeds)
    print(f"{spec.name}: {plural(len(spec.methods), 'method')} x "
          f"{plural(len(spec.seeds), 'seed')}, {spec.hours:g} simulated h each, against "
          f"{spec.opponent} -> {out}/")
    bar = tqdm(total=runs * spec.cycles, unit="cyc", unit_scale=True, file=sys.stderr,
               disable=args.quiet or None, desc=spec.name, smoothing=0.05)
    # tqdm draws no bar when stderr is no terminal (a log file, nohup, CI): lines then.
    lines = None if args.quiet or not bar.disable else ProgressLines(spec.name, sys.stderr)
    start = time.perf_counter()
    fresh: list[RunResult] = []

    def on_progress(n: int, total: int) -> None:
        bar.update(n)
        if lines is not None:
            lines.update(n, total)

    def on_result(r: RunResult) -> None:
        mean = sum(r.rates) / len(r.rates) if r.rates else 0.0
        line = (f"  done {r.method} seed {r.seed}: {mean:.2f} goals/100 s on average, "
                f"last window {r.rates[-1]:.2f}" if r.rates else f"  done {r.method}")
        if r.theta is not None:
            line += "  theta [" + ", ".join(f"{w:+.2f}" for w in r.theta) + "]"
        tqdm.write(line + f"  ({r.wall_seconds:.0f} s)", file=sys.stdout)
        fresh.append(r)

    if args.mode == "distributed":
        bar.close()
        from psp_ros.launch.experiment import run_experiment_distributed

        def on_start(method, seed: int, index: int, count: int) -> None:
            print(f"  run {index}/{count}: {method.name} seed {seed}, distributed "
                  f"({spec.cycles} cycles) -> {out}/distributed/", flush=True)

        results = run_experiment_distributed(
            spec, out, args.players_per_process, on_start=on_start, on_result=on_result,
            status_stream=None if args.quiet else sys.stderr)
    else:
        try:
            results = run_experiment(spec, out, args.jobs, on_progress, on_result)
        except KeyboardInterrupt:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # leaving: a second Ctrl-C waits
            bar.close()
            print(f"psp-ros experiment: interrupted; the finished runs and the unfinished "
                  f"ones' checkpoints are in {out}/: run the same command again to go on",
                  file=sys.stderr)
            return 130
        bar.close()
    summary = write_outputs(spec, results, out, invocation(spec_file, args))
    reused = len(results) - len(fresh)
    print(f"{spec.name} finished in {time.perf_counter() - start:.0f} s"
          + (f" ({plural(reused, 'run')} finished earlier "
             f"{'was' if reused == 1 else 'were'} reused)" if reused else ""))
    one_seed = len(spec.seeds) == 1
    for name, m in summary["methods"].items():
        theta = ("  theta [" + ", ".join(f"{w:+.2f}" for w in m["theta"]) + "]"
                 if "theta" in m else "")
        mean_ci, start_ci, end_ci, final_ci = (
            "" if one_seed else f" +- {m[key]:.2f}"
            for key in ("mean_ci95", "start_ci95", "end_ci95", "final_ci95"))
        print(f"  {name:14s} mean {m['mean']:5.2f}{mean_ci}  start {m['start']:5.2f}{start_ci}"
              f"  end {m['end']:5.2f}{end_ci}  "
              f"last {hours_text(m['final_hours'])} {m['final']:5.2f}{final_ci}{theta}")
    short = [m for m in summary["methods"].values() if m["short_run"]]
    if short:
        print(f"  (runs shorter than 2 h: start and end are their first and last "
              f"{hours_text(short[0]['span_hours'])}, not hours)")
    if one_seed:
        print("  (one seed: no confidence interval"
              + (f"; the spec has {len(base.seeds)}: leave out --seeds to run them all)"
                 if len(base.seeds) > 1 else ")"))
    print(f"wrote {out}/curves.csv, curves_mean.csv, summary.json, {spec.name}.png")
    return 0


def report(args: argparse.Namespace) -> int:
    page = write_report(args.results, args.out)
    print(f"wrote {page}")
    return 0
