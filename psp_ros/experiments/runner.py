"""Running an experiment spec: every (method, seed) run headless, in parallel, resumable.

Layout of an experiment's output folder (results/<name>/ by default):

    runs/<method>_seed<k>.json    one finished run: its windowed rates, score, theta
    checkpoints/<method>_seed<k>.pkl   the whole match (world, teams, learner) of an
                                  unfinished run, written at every window: a killed
                                  experiment continues from there, bit for bit
    policies/<method>_seed<k>.yaml     the legacy policy a psp run learned
    curves.csv, curves_mean.csv, summary.json, <name>.png   (see psp_ros.experiments.stats)

Runs are independent processes (one per core by default); the main process shows one
progress bar over all runs' cycles with an ETA.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import pickle
import queue as queue_module
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from psp_ros.config import ConfigError, config_dir, load_yaml
from psp_ros.experiments.match import Match, build_team
from psp_ros.experiments.metrics import WindowedRate
from psp_ros.experiments.provenance import config_digest, match_code_digest
from psp_ros.experiments.spec import ExperimentSpec, Method
from psp_ros.learning import load_learner_config
from psp_ros.plans import load_pool
from psp_ros.plans.features import FEATURE_DEFINITION
from psp_ros.sim.config import load_sim_config
from psp_ros.teams.planning import PlanningTeam

PROGRESS_EVERY = 3000  # cycles between progress messages from a worker


@dataclass(slots=True)
class RunResult:
    """One finished (method, seed) run."""

    method: str
    seed: int
    cycles: int
    window_cycles: int
    rates: list[float]  # goals per 100 s of each window, in order
    score: list[int]  # final (ours, theirs)
    theta: list[float] | None  # final policy weights (psp), else None
    decisions: int | None
    wall_seconds: float
    fingerprint: str  # of the spec parts that decide this run's result

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1)


def run_key(method: str, seed: int) -> str:
    return f"{method}_seed{seed}"


def fingerprint(spec: ExperimentSpec, method: Method) -> str:
    """What must be equal for a stored run or checkpoint to be reused: the spec's part
    for this method, the plan pool's content, the simulator and planning files, and
    for a learning team (psp) the learner settings and the feature definition. Random
    choice and individual skills use neither, so changing them replays only the psp
    runs. The code that plays the match counts too (``match_code_digest``), so a changed
    team is replayed, not reused; docstrings and config comments do not count."""
    learns = method.team == "psp"
    pool = None if method.pool is None else load_pool(config_dir() / method.pool).identity
    names = ("sim.yaml", "learning.yaml", "planning.yaml") if learns \
        else ("sim.yaml", "planning.yaml")
    files = {name: config_digest(config_dir() / name) for name in names}
    parts = {"method": asdict(method), "opponent": spec.opponent, "cycles": spec.cycles,
             "window": spec.window_cycles, "pool": pool, "config": files,
             "code": match_code_digest()}
    if learns:
        parts.update(learning=spec.learning, features=FEATURE_DEFINITION)
    return json.dumps(parts, sort_keys=True)


def policy_path(results_root: Path, experiment: str, method: str, seed: int) -> Path:
    return results_root / experiment / "policies" / f"{run_key(method, seed)}.yaml"


def start_policy(method: Method, seed: int, results_root: Path) -> Path | None:
    """The legacy policy ``method`` starts from for ``seed`` (None: a fresh one).

    Raises ConfigError saying which experiment to run first when it is missing.
    """
    if method.policy_from is None:
        return None
    src = method.policy_from
    policy = policy_path(results_root, src.experiment, src.method, seed)
    if not policy.exists():
        raise ConfigError(
            f"method {method.name} starts from the policy of {src.experiment}/{src.method} "
            f"seed {seed}, but {policy} does not exist: run "
            f"'psp-ros experiment config/experiments/{src.experiment}.yaml' first "
            f"(with the same --out root and seeds)")
    return policy


def _make_match(spec: ExperimentSpec, method: Method, seed: int, results_root: Path) -> Match:
    cfg = load_sim_config()
    policy = start_policy(method, seed, results_root)
    learner = None
    if method.team == "psp":
        learner = load_learner_config({**load_yaml(config_dir() / "learning.yaml"),
                                       **spec.learning})
    pool = None if method.pool is None else config_dir() / method.pool

    def home(rng):
        return build_team(method.team, cfg, rng, pool=pool, policy=policy,
                          reset_trace=method.reset_trace, learning=learner)

    return Match(home, spec.opponent, cfg, seed)


def run_one(spec: ExperimentSpec, method: Method, seed: int, out: Path,
            progress: Callable[[str, int], None] | None = None) -> RunResult:
    """Play one run to the end (continuing from its checkpoint if there is one)."""
    key = run_key(method.name, seed)
    fp = fingerprint(spec, method)
    ckpt = out / "checkpoints" / f"{key}.pkl"
    start = time.perf_counter()
    state = None
    if ckpt.exists():
        with ckpt.open("rb") as f:
            saved = pickle.load(f)
        if saved.get("fingerprint") == fp:
            state = saved
    if state is None:
        match = _make_match(spec, method, seed, out.parent)
        window = WindowedRate(spec.window_cycles)
        done = 0
    else:
        match, window, done = state["match"], state["window"], state["done"]
    if progress is not None and done:
        progress(key, done)
    reported = done
    while done < spec.cycles:
        state_now = match.step()
        done += 1
        if window.update(state_now.score[0]) is not None and done < spec.cycles:
            _save_checkpoint(ckpt, {"fingerprint": fp, "match": match, "window": window,
                                    "done": done})
        if progress is not None and done - reported >= PROGRESS_EVERY:
            progress(key, done - reported)
            reported = done
    if progress is not None and done > reported:
        progress(key, done - reported)
    team = match.home
    theta = decisions = None
    if isinstance(team, PlanningTeam):
        decisions = team.chooser.decisions
        if method.team == "psp":
            theta = [float(w) for w in team.chooser.theta]
            path = policy_path(out.parent, spec.name, method.name, seed)
            path.parent.mkdir(parents=True, exist_ok=True)
            team.save_policy(path)
    result = RunResult(method.name, seed, spec.cycles, spec.window_cycles, window.rates,
                       list(match.referee.score), theta, decisions,
                       round(time.perf_counter() - start, 2), fp)
    save_result(out, result)
    ckpt.unlink(missing_ok=True)
    return result


def save_result(out: Path, result: RunResult) -> Path:
    """Write a finished run to ``out/runs/`` (where ``load_finished`` looks)."""
    path = out / "runs" / f"{run_key(result.method, result.seed)}.json"
    _atomic_write(path, result.to_json().encode())
    return path


def _atomic_write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _save_checkpoint(path: Path, payload: dict[str, Any]) -> None:
    _atomic_write(path, pickle.dumps(payload, protocol=pickle.HIGHEST_PROTOCOL))


def fingerprints(spec: ExperimentSpec) -> dict[str, str]:
    """Each method's fingerprint under the code and config/ as they are now."""
    return {m.name: fingerprint(spec, m) for m in spec.methods}


def load_finished(spec: ExperimentSpec, out: Path,
                  expected: dict[str, str]) -> dict[str, RunResult]:
    """The runs of ``spec`` already finished in ``out`` whose fingerprint is ``expected``'s
    for their method (``fingerprints(spec)``)."""
    found = {}
    for m in spec.methods:
        fp = expected[m.name]
        for seed in spec.seeds:
            path = out / "runs" / f"{run_key(m.name, seed)}.json"
            if path.exists():
                data = json.loads(path.read_text())
                if data.get("fingerprint") == fp:
                    found[run_key(m.name, seed)] = RunResult(**data)
    return found


# --- parallel execution -----------------------------------------------------------------
_QUEUE: Any = None


def _init_worker(queue: Any) -> None:
    global _QUEUE  # the worker process's one channel back to the parent
    _QUEUE = queue


def _worker(spec: ExperimentSpec, method: Method, seed: int, out: Path) -> RunResult:
    return run_one(spec, method, seed, out, progress=lambda k, n: _QUEUE.put((k, n)))


def run_experiment(spec: ExperimentSpec, out: Path, jobs: int | None = None,
                   on_progress: Callable[[int, int], None] | None = None,
                   on_result: Callable[[RunResult], None] | None = None
                   ) -> dict[str, RunResult]:
    """Run every unfinished (method, seed) of ``spec``; returns all results by run key.

    on_progress(cycles_just_done, cycles_total) and on_result(result) are called in this
    process, for a progress bar and log lines.
    """
    out.mkdir(parents=True, exist_ok=True)
    expected = fingerprints(spec)
    results = load_finished(spec, out, expected)
    todo = [(m, s) for m in spec.methods for s in spec.seeds
            if run_key(m.name, s) not in results]
    total = len(spec.methods) * len(spec.seeds) * spec.cycles
    if on_progress is not None:
        on_progress(len(results) * spec.cycles, total)
    if not todo:
        return results
    # Policies this spec reads must exist before any worker starts: fail early and clearly.
    for m, s in todo:
        if m.policy_from is not None:
            src = m.policy_from
            if not policy_path(out.parent, src.experiment, src.method, s).exists():
                _make_match(spec, m, s, out.parent)  # raises the explanatory ConfigError
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo)))
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    with ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_init_worker,
                             initargs=(queue,)) as pool:
        pending = {pool.submit(_worker, spec, m, s, out) for m, s in todo}
        while pending:
            finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            _drain(queue, on_progress, total)
            for fut in finished:
                result = fut.result()
                results[run_key(result.method, result.seed)] = result
                if on_result is not None:
                    on_result(result)
        _drain(queue, on_progress, total)
    refuse_mixed_settings(spec, results, expected)
    return results


def refuse_mixed_settings(spec: ExperimentSpec, results: dict[str, RunResult],
                          expected: dict[str, str]) -> None:
    """ConfigError if some runs were played under other settings than ``expected``.

    Each run reads config/ and the code when it starts, so editing config/learning.yaml
    (or the code) while an experiment runs makes its later runs differ from its earlier
    ones. Every run is already saved with the fingerprint it was played under, so
    nothing is lost: running the experiment again replays only the runs made under the
    settings that are no longer current.
    """
    changed = sorted(key for key, r in results.items() if r.fingerprint != expected[r.method])
    if changed:
        raise ConfigError(
            f"{spec.name}: config/ or the code changed while the experiment ran, so "
            f"{', '.join(changed)} played under other settings than the runs before; no "
            f"curves were written. Every run is saved with the settings it used: run "
            f"'psp-ros experiment' again to replay the others under the current ones.")


def _drain(queue: Any, on_progress: Callable[[int, int], None] | None, total: int) -> None:
    while True:
        try:
            _, n = queue.get_nowait()
        except (queue_module.Empty, OSError, ValueError):  # empty, or closed at shutdown
            return
        if on_progress is not None:
            on_progress(n, total)
