"""``psp-ros bench soak``: memory and file descriptors of a long distributed match.

It launches one distributed PSP match (home psp, away opp_a, lockstep; by default
72,000 cycles, 2 simulated hours) and samples every node process the launcher started
(the referee, the player processes, the opponent) and the launcher itself: its RSS
(``VmRSS`` of /proc/PID/status, with ``RssAnon``, the part that is the process's own
heap and not mapped files or shared memory) and its open file descriptors
(/proc/PID/fd). A node that is started again has a new pid: it is followed by name.

The samples are taken at the launcher's status ticks (every ``--sample-every`` seconds,
5 by default), each with the referee's cycle of that tick (its /diagnostics ``cycle``,
published every second), so the 20 % mark is chosen
by cycle: the first sample at or after 20 % of the cycles; the end is the last sample
followed by a higher cycle (every node still played then, none was closing down). The
growth of each process is (end - mark) / mark in percent; the goal is under 5 % for
every process, with 0 misses. Progress goes to stderr (a line every
``--progress-every`` seconds); the last line on stdout is one JSON object. Every sample
is in RUN_DIR/soak_samples.jsonl (kept with ``--run-dir``, or when the match fails).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

from psp_ros.args import given_path, positive_float, seed

MARK_FRACTION = 0.2
GOAL_PCT = 5.0
MIN_CYCLES = 1000
TICK_S = 0.5  # the launcher's status tick with a terminal (psp_ros.launch.monitor)
LOCKSTEP_TIMEOUT_S = 5.0  # as psp-ros bench distributed: a miss is a real stall
LAUNCHER = "launcher"  # the sampled launcher process (reported, not in the goal)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``psp-ros bench soak`` (registered by psp_ros.cli.bench)."""
    p.add_argument("--cycles", type=int, default=72_000,
                   help="cycles of the match (default 72000 = 2 simulated hours)")
    p.add_argument("--seed", type=seed, default=1)
    p.add_argument("--players-per-process", type=int, choices=(1, 11), default=1,
                   help="1: 13 node processes (default); 11: the players in one process")
    p.add_argument("--sample-every", type=positive_float, default=5.0,
                   help="seconds between samples (default 5; at least 0.5, the launcher's "
                        "status tick)")
    p.add_argument("--progress-every", type=positive_float, default=30.0,
                   help="seconds between progress lines on stderr (default 30)")
    p.add_argument("--run-dir", type=given_path, default=None,
                   help="keep the run's logs and samples in this new or empty folder "
                        "(default: a temporary folder, removed after a good run)")
    p.set_defaults(func=run)


# --- samples and their maths (no ROS) ---------------------------------------------------
@dataclass(frozen=True, slots=True)
class ProcSample:
    """One process at one sample: RSS and its anonymous part in kB, open fds."""

    pid: int
    rss_kb: int
    rss_anon_kb: int
    fds: int


@dataclass(frozen=True, slots=True)
class Sample:
    """Every process at one moment: ``t`` seconds since the start, the referee's cycle."""

    t: float
    cycle: int | None
    procs: dict[str, ProcSample] = field(default_factory=dict)


def load_samples(path: Path) -> list[Sample]:
    """The samples a Sampler wrote to ``path`` (one JSON object a line)."""
    samples = []
    with path.open() as f:
        for line in f:
            d = json.loads(line)
            samples.append(Sample(d["t"], d["cycle"], {n: ProcSample(**p) for n, p in
                                                       d["procs"].items()}))
    return samples


def read_proc(pid: int, proc_root: Path = Path("/proc")) -> ProcSample | None:
    """RSS, anonymous RSS and open fds of ``pid`` (None: gone, or a zombie)."""
    try:
        status = (proc_root / str(pid) / "status").read_text()
        fds = len(os.listdir(proc_root / str(pid) / "fd"))
    except OSError:
        return None
    values: dict[str, int] = {}
    for line in status.splitlines():
        key, _, rest = line.partition(":")
        if key in ("VmRSS", "RssAnon"):
            values[key] = int(rest.split()[0])
    if "VmRSS" not in values:  # a zombie has no memory lines
        return None
    return ProcSample(pid, values["VmRSS"], values.get("RssAnon", 0), fds)


_CYCLE = re.compile(r"^cycle (\d+) ")
_MISSES = re.compile(r"\bmisses (\d+)\b")
_RATE = re.compile(r"\b([\d.]+) cycles/s\b")


def parse_status(line: str) -> tuple[int | None, int | None, float | None]:
    """(cycle, misses, cycles/s) of the launcher's status line; None where absent."""
    cycle, misses, rate = _CYCLE.search(line), _MISSES.search(line), _RATE.search(line)
    return (int(cycle.group(1)) if cycle else None, int(misses.group(1)) if misses else None,
            float(rate.group(1)) if rate else None)


def growth_pct(mark: float, end: float) -> float:
    """Growth from ``mark`` to ``end`` in percent (0 when both are 0)."""
    if mark <= 0:
        return 0.0 if end <= 0 else float("inf")
    return 100.0 * (end - mark) / mark


def mark_index(samples: Sequence[Sample], cycles: int, fraction: float = MARK_FRACTION) -> int:
    """Index of the first sample at or after ``fraction`` of ``cycles`` (by cycle)."""
    target = fraction * cycles
    for i, s in enumerate(samples):
        if s.cycle is not None and s.cycle >= target:
            return i
    raise ValueError(f"no sample at or after cycle {target:.0f} ({fraction:.0%} of {cycles})")


def end_index(samples: Sequence[Sample]) -> int:
    """Index of the last sample the referee stepped on from: the last one whose cycle is
    below the highest cycle any sample saw. (In lockstep the referee steps only with
    every node's command, so every node was still playing then; a later sample may have
    caught the nodes closing down after TIME_OVER.)"""
    cycles = [s.cycle for s in samples if s.cycle is not None]
    top = max(cycles, default=None)
    for i in range(len(samples) - 1, -1, -1):
        c = samples[i].cycle
        if c is not None and top is not None and c < top:
            return i
    raise ValueError("no sample before the referee's last reported cycle")


def soak_figures(samples: Sequence[Sample], cycles: int, fraction: float = MARK_FRACTION,
                 goal_pct: float = GOAL_PCT, exclude: Sequence[str] = (LAUNCHER,),
                 end: int | None = None) -> dict[str, Any]:
    """Each process's RSS and fds at the mark (``fraction`` of ``cycles``, by cycle) and at
    the end (``end_index``, or sample index ``end``), their growth in percent, the
    largest, and whether every process but ``exclude`` grew less than ``goal_pct``. A
    process started again after the mark has another pid at the end: ``restarted``."""
    i = mark_index(samples, cycles, fraction)
    j = end_index(samples) if end is None else range(len(samples))[end]
    if j <= i:
        raise ValueError(f"no sample of the running match after the {fraction:.0%} mark "
                         f"(cycle {samples[i].cycle}): nothing to compare it with")
    first, last = samples[i], samples[j]
    after = samples[i:j + 1]
    procs: dict[str, dict[str, Any]] = {}
    for name in sorted(set(first.procs) & set(last.procs), key=_process_order):
        a, b = first.procs[name], last.procs[name]
        peak = max(s.procs[name].rss_kb for s in after if name in s.procs)
        procs[name] = {
            "rss_kb_mark": a.rss_kb, "rss_kb_end": b.rss_kb, "rss_kb_peak": peak,
            "rss_growth_pct": round(growth_pct(a.rss_kb, b.rss_kb), 2),
            "rss_anon_growth_pct": round(growth_pct(a.rss_anon_kb, b.rss_anon_kb), 2),
            "fds_mark": a.fds, "fds_end": b.fds,
            "fd_growth_pct": round(growth_pct(a.fds, b.fds), 2),
            "restarted": a.pid != b.pid,
        }
    goal = {n: p for n, p in procs.items() if n not in exclude}
    max_rss = max((p["rss_growth_pct"] for p in goal.values()), default=0.0)
    max_fds = max((p["fd_growth_pct"] for p in goal.values()), default=0.0)
    return {
        "mark_by": "cycle", "mark_fraction": fraction,
        "mark_cycle": first.cycle, "end_cycle": last.cycle,
        "mark_t_s": round(first.t, 1), "end_t_s": round(last.t, 1),
        "samples_after_mark": len(after), "processes": procs,
        "max_rss_growth_pct": max_rss, "max_fd_growth_pct": max_fds,
        "max_growth_pct": max(max_rss, max_fds),
        "goal_pct": goal_pct,
        "all_under_goal": bool(goal) and max(max_rss, max_fds) < goal_pct,
        "missing": sorted((set(first.procs) ^ set(last.procs)) - set(exclude)),
    }


def _process_order(name: str) -> tuple[int, int, str]:
    """referee, player_1..player_11 (players), opponent..., launcher."""
    head = {"referee": 0, "players": 1, LAUNCHER: 9}
    if name.startswith("player_") and name[7:].isdigit():
        return (1, int(name[7:]), name)
    return (head.get(name, 2 if name.startswith("opponent") else 8), 0, name)


# --- sampling a running launcher --------------------------------------------------------
class Sampler:
    """Takes a sample of the launcher's processes at each of its status ticks.

    Every sample goes to ``samples_path`` (``load_samples`` reads them back); in memory
    it keeps only the mark's and the latest, so that the launcher's own RSS, which is
    sampled too, does not grow with the length of the run."""

    def __init__(self, cycles: int, samples_path: Path, progress: TextIO,
                 progress_every: float, sample_every: float = 5.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.cycles = cycles
        self.sample_every = sample_every
        self.count = 0
        self.mark: Sample | None = None
        self.misses: int | None = None
        self.rate: float | None = None
        self.path = samples_path
        self._progress = progress
        self._every = progress_every
        self._clock = clock
        self._start = clock()
        self._last_line = self._start
        self._last_sample: float | None = None
        self._pids: dict[str, int] = {}

    def tick(self, status_line: str, pids: dict[str, int]) -> Sample | None:
        """At a status tick: a sample (``take``) if ``sample_every`` has passed."""
        now = self._clock()
        if self._last_sample is not None and now - self._last_sample < self.sample_every:
            return None
        self._last_sample = now
        return self.take(status_line, pids)

    def take(self, status_line: str, pids: dict[str, int]) -> Sample:
        """Sample ``pids`` (name -> pid) now, at the cycle the status line reports."""
        cycle, misses, rate = parse_status(status_line)
        self.misses = misses if misses is not None else self.misses
        self.rate = rate if rate is not None else self.rate
        procs = {n: s for n, pid in pids.items() if (s := read_proc(pid)) is not None}
        sample = Sample(self._clock() - self._start, cycle, procs)
        self.count += 1
        if self.mark is None and cycle is not None and cycle >= MARK_FRACTION * self.cycles:
            self.mark = sample
        with self.path.open("a") as f:
            f.write(json.dumps({"t": round(sample.t, 2), "cycle": cycle,
                                "procs": {n: asdict(p) for n, p in procs.items()}}) + "\n")
        for name, pid in pids.items():
            old = self._pids.get(name)
            if old is not None and old != pid:
                self._say(f"{name} runs again with pid {pid} (was {old}): followed by name")
        self._pids = dict(pids)
        if self._clock() - self._last_line >= self._every:
            self._last_line = self._clock()
            self._say(self.progress_line(sample))
        return sample

    def progress_line(self, sample: Sample) -> str:
        elapsed = sample.t
        cycle = sample.cycle or 0
        nodes = {n: p for n, p in sample.procs.items() if n != LAUNCHER}
        rss_mb = sum(p.rss_kb for p in nodes.values()) / 1024
        parts = [f"soak: cycle {cycle:,}/{self.cycles:,} ({100 * cycle / self.cycles:.0f} %)",
                 f"{self.rate if self.rate is not None else '?'} cycles/s",
                 f"misses {self.misses if self.misses is not None else '?'}",
                 f"RSS {rss_mb:,.0f} MB in {len(nodes)} processes",
                 f"fds {sum(p.fds for p in nodes.values())}"]
        try:  # the match runs on: the latest sample is its end so far
            fig = soak_figures([s for s in (self.mark, sample) if s is not None],
                               self.cycles, end=-1)
        except ValueError:
            pass  # before the mark
        else:
            worst = max((n for n in fig["processes"] if n != LAUNCHER),
                        key=lambda n: fig["processes"][n]["rss_growth_pct"], default=None)
            if worst is not None:
                parts.append(f"since the 20 % mark: max RSS {worst} "
                             f"{fig['processes'][worst]['rss_growth_pct']:+.2f} %, "
                             f"max fds {fig['max_fd_growth_pct']:+.1f} %")
        parts.append(f"{_clock_text(elapsed)} so far")
        if cycle > 0 and self.rate:
            parts.append(f"about {_clock_text((self.cycles - cycle) / self.rate)} left")
        return "  ".join(parts)

    def _say(self, text: str) -> None:
        print(text, file=self._progress, flush=True)


def _clock_text(seconds: float) -> str:
    s = max(0, round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else \
        f"{s // 60}:{s % 60:02d}"


def _launcher_class() -> type:
    """Launcher whose status line is a sample (imports ROS only when a match runs)."""
    from psp_ros.launch.supervisor import Launcher

    class SampledLauncher(Launcher):
        sampler: Sampler | None = None

        def show_status(self, text: str) -> None:
            # Called by the monitor at each status tick, in its thread: the children
            # (respawned ones with their new pid) are read where they change.
            if self.sampler is not None:
                pids = {n: c.pid for n, c in self.children.items() if c.running()}
                pids[LAUNCHER] = os.getpid()
                self.sampler.tick(text, pids)

    return SampledLauncher


class _Ticks(io.StringIO):
    """The launcher's status stream: a terminal to the monitor, so that it ticks every
    TICK_S (not every 5 s); nothing is written to it (show_status samples instead)."""

    def isatty(self) -> bool:
        return True


def run(args: argparse.Namespace) -> int:
    from psp_ros.cli.bench_distributed import transport_in_use
    from psp_ros.launch.config import check_config, load_match_config
    from psp_ros.ros.transport import domain_id_problem

    if args.cycles < MIN_CYCLES:
        raise ValueError(f"--cycles must be >= {MIN_CYCLES}, got {args.cycles}")
    problem = domain_id_problem()
    if problem:
        raise ValueError(problem)
    if args.run_dir is not None and args.run_dir.exists() and (
            not args.run_dir.is_dir() or any(args.run_dir.iterdir())):
        raise ValueError(f"--run-dir {args.run_dir}: not a new or empty folder")
    if args.sample_every < TICK_S:
        raise ValueError(f"--sample-every must be >= {TICK_S} (the launcher's status tick), "
                         f"got {args.sample_every}")
    cfg = load_match_config(None, seed=args.seed, max_cycles=args.cycles, home="psp",
                            away="opp_a", mode="lockstep",
                            players_per_process=args.players_per_process,
                            lockstep_timeout=LOCKSTEP_TIMEOUT_S)
    check_config(cfg)
    run_dir = args.run_dir or Path(tempfile.mkdtemp(prefix="psp_soak_"))
    run_dir.mkdir(parents=True, exist_ok=True)
    sampler = Sampler(args.cycles, run_dir / "soak_samples.jsonl", sys.stderr,
                      args.progress_every, args.sample_every)
    out = io.StringIO()
    launcher = _launcher_class()(cfg, run_dir, out=out, status_stream=_Ticks())
    launcher.sampler = sampler
    print(f"soak: {args.cycles:,} cycles of psp v opp_a (seed {args.seed}, "
          f"{13 if args.players_per_process == 1 else 3} processes), run folder {run_dir}",
          file=sys.stderr, flush=True)
    start = time.monotonic()
    code, summary = launcher.run()
    wall = time.monotonic() - start
    (run_dir / "launcher.out").write_text(out.getvalue())
    if code != 0 or summary is None:
        print(out.getvalue()[-2000:], file=sys.stderr, end="")
        print(f"psp-ros bench soak: error: the match failed (exit {code}); its logs and "
              f"samples are in {run_dir}", file=sys.stderr)
        return 1
    try:
        figures = soak_figures(load_samples(sampler.path), args.cycles)
    except ValueError as exc:
        print(f"psp-ros bench soak: error: {exc}; samples in {run_dir}", file=sys.stderr)
        return 1
    misses = int(summary["misses"]["total"])
    result: dict[str, Any] = {
        "bench": "soak", "cycles": int(summary["cycles"]), "seed": args.seed,
        "home": "psp", "away": "opp_a", "players_per_process": args.players_per_process,
        "lockstep_timeout_s": LOCKSTEP_TIMEOUT_S, "sample_every_s": args.sample_every,
        "samples": sampler.count, **figures,
        "misses": misses, "misses_goal": 0,
        "ok": figures["all_under_goal"] and misses == 0,
        "cycles_per_second": summary["cycles_per_second"],
        "match_wall_seconds": summary["wall_seconds"], "wall_seconds": round(wall, 1),
        "score": summary["score"], "transport": transport_in_use(),
    }
    if args.run_dir is None:
        shutil.rmtree(run_dir, ignore_errors=True)
    print(f"soak: {result['cycles']:,} cycles at {result['cycles_per_second']} cycles/s, "
          f"misses {misses}; growth from cycle {figures['mark_cycle']:,} to "
          f"{figures['end_cycle']:,}: max RSS {figures['max_rss_growth_pct']:+.2f} %, "
          f"max fds {figures['max_fd_growth_pct']:+.2f} % (goal under {GOAL_PCT:g} %): "
          f"{'ok' if result['ok'] else 'NOT MET'}", file=sys.stderr, flush=True)
    print(json.dumps(result))
    return 0
