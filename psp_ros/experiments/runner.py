"""Running an experiment spec: every (method, seed) run headless, in parallel, resumable.

Layout of an experiment's output folder (results/<name>/ by default):

    runs/<method>_seed<k>.json    one finished run: its windowed rates, score, theta
    checkpoints/<method>_seed<k>.json  how far an unfinished run got (written at every
                                  window) and a digest of its match there: a killed
                                  experiment replays the run to that cycle, checks the
                                  digest, and goes on, bit for bit (see run_one)
    policies/<method>_seed<k>.yaml     the legacy policy a psp run learned
    curves.csv, curves_mean.csv, summary.json, <name>.png   (see psp_ros.experiments.stats)

Runs are independent processes (one per core by default); the main process shows one
progress bar over all runs' cycles with an ETA.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import multiprocessing as mp
import os
import queue as queue_module
import shlex
import signal
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, NoReturn

from psp_ros.config import ConfigError, config_dir, did_you_mean
from psp_ros.experiments.match import Match
from psp_ros.experiments.metrics import WindowedRate
from psp_ros.experiments.provenance import config_digest, match_code_digest
from psp_ros.experiments.spec import (
    ExperimentSpec,
    Method,
    known_specs,
    load_spec,
    spec_argument,
)
from psp_ros.learning import check_checkpoint
from psp_ros.plans import load_pool
from psp_ros.plans.features import FEATURE_DEFINITION, feature_count_problem
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import state_digest
from psp_ros.teams import build_team, team_names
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
    # The learner's decision count at the end, from theta 0 (psp), else None: a run
    # from a legacy policy includes the decisions of the runs that learned it.
    decisions: int | None
    wall_seconds: float
    fingerprint: str  # of the spec parts that decide this run's result

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=1)


def run_key(method: str, seed: int) -> str:
    return f"{method}_seed{seed}"


def fingerprint(spec: ExperimentSpec, method: Method, seed: int, results_root: Path) -> str:
    """The run's fingerprint: its method's settings (``method_settings``) and, for a run
    that starts from a saved policy (``policy_from``), that file's SHA-256 (under
    ``results_root``; None while it does not exist), so running the spec that wrote
    it again replays the runs that started from the old one."""
    return _with_start_policy(method_settings(spec, method), method, seed, results_root)


def method_settings(spec: ExperimentSpec, method: Method) -> dict[str, Any]:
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
    return parts


def _with_start_policy(settings: dict[str, Any], method: Method, seed: int,
                       results_root: Path) -> str:
    parts = dict(settings)
    if method.policy_from is not None:
        src = method.policy_from
        policy = policy_path(results_root, src.experiment, src.method, seed)
        try:
            parts["start_policy"] = hashlib.sha256(policy.read_bytes()).hexdigest()
        except FileNotFoundError:
            parts["start_policy"] = None
    return json.dumps(parts, sort_keys=True)


def policy_path(results_root: Path, experiment: str, method: str, seed: int) -> Path:
    """Where a later spec finds the policy ``experiment``'s run learned: under the results
    root, in the experiment's own folder (``ROOT/fig5/policies/psp_seed1.yaml``)."""
    return own_policy_path(results_root / experiment, method, seed)


def own_policy_path(out: Path, method: str, seed: int) -> Path:
    """Where a run writes its learned policy: in its own output folder, whatever its
    name (``--out``), never in another folder; ``policy_path`` finds it when ``out`` is
    ``ROOT/<spec name>``."""
    return out / "policies" / f"{run_key(method, seed)}.yaml"


def start_policy(method: Method, seed: int, results_root: Path) -> Path | None:
    """The legacy policy ``method`` starts from for ``seed`` (None: a fresh one).

    Raises ConfigError when it is missing, saying why: the experiment it names has no
    spec, or no such method, or one that learns no policy; else which spec to run first.
    """
    if method.policy_from is None:
        return None
    src = method.policy_from
    policy = policy_path(results_root, src.experiment, src.method, seed)
    if policy.exists():
        return policy
    head = f"method {method.name} starts from the policy of {src.experiment}/{src.method}"
    spec_file = source_spec(results_root, src.experiment)
    methods = _source_methods(results_root, src.experiment, spec_file)
    where = (spec_argument(spec_file) if spec_file is not None
             else str(results_root / src.experiment / "summary.json"))
    if methods is None and (results_root / src.experiment).is_dir():
        raise ConfigError(
            f"{head} seed {seed}, but {src.experiment} has not finished: no "
            f"{policy.name} and no summary.json in {results_root / src.experiment}/: "
            f"run its spec with --out {results_root / src.experiment} first")
    if methods is None:
        raise ConfigError(
            f"{head}, but there is no experiment spec {src.experiment!r} (no "
            f"config/experiments/{src.experiment}.yaml, and no results in "
            f"{results_root / src.experiment}/); known specs: {', '.join(known_specs())}: "
            f"name one of them in policy_from")
    if src.method not in methods:
        raise ConfigError(
            f"{head}, but {src.experiment} ({where}) has no method {src.method!r}; its "
            f"methods: {', '.join(methods)}: name one of them in policy_from")
    if methods[src.method] not in (None, "psp"):
        psp = [name for name, team in methods.items() if team == "psp"]
        raise ConfigError(
            f"{head}, but {src.experiment}'s method {src.method} is {methods[src.method]}, "
            f"which learns no policy; "
            + (f"its psp methods: {', '.join(psp)}" if psp else "it has no psp method"))
    if spec_file is None:
        raise ConfigError(
            f"{head} seed {seed}, but {policy} does not exist: run {src.experiment}'s "
            f"spec with --out {results_root / src.experiment} first (with the same seeds)")
    # The command goes last and unquoted: spec_argument quotes a path for the shell.
    out = results_root / src.experiment
    where_to = "" if results_root == Path("results") else f" --out {shlex.quote(str(out))}"
    raise ConfigError(f"{head} seed {seed}, but {policy} does not exist; run first, with "
                      f"the same seeds: psp-ros experiment {spec_argument(spec_file)}"
                      f"{where_to}")


def source_spec(results_root: Path, experiment: str) -> Path | None:
    """The spec of the experiment a ``policy_from`` names: the one its results folder
    (``results_root/experiment``) says it ran (summary.json), else
    config/experiments/<experiment>.yaml; None when neither is there."""
    invocation = _summary(results_root / experiment).get("invocation")
    recorded = invocation.get("spec") if isinstance(invocation, dict) else None
    if isinstance(recorded, str) and Path(recorded).is_file():
        return Path(recorded)
    bundled = config_dir() / "experiments" / f"{experiment}.yaml"
    return bundled if bundled.is_file() else None


def _summary(folder: Path) -> dict[str, Any]:
    try:
        data = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _source_methods(results_root: Path, experiment: str,
                    spec_file: Path | None) -> dict[str, str | None] | None:
    """The methods of a ``policy_from`` experiment and their teams: from its spec, else
    (team unknown: None) from its results' summary.json; None when neither says."""
    if spec_file is not None:
        with contextlib.suppress(ConfigError):
            return {m.name: m.team for m in load_spec(spec_file).methods}
    methods = _summary(results_root / experiment).get("methods")
    return dict.fromkeys(methods) if isinstance(methods, dict) else None


def check_opponent(spec: ExperimentSpec) -> None:
    """ConfigError unless the spec's opponent is a registered team (they are listed)."""
    names = team_names()
    if spec.opponent not in names:
        raise ConfigError(f"opponent {spec.opponent!r} is not a team"
                          f"{did_you_mean(spec.opponent, names)}; valid teams: "
                          f"{', '.join(names)}")


def check_pools(spec: ExperimentSpec) -> None:
    """ConfigError for a method whose plan pool is not there (pools are under config/)."""
    for m in spec.methods:
        if m.pool is not None and not (config_dir() / m.pool).exists():
            raise ConfigError(f"method {m.name}: no plan pool {m.pool!r} "
                              f"({config_dir() / m.pool} does not exist)")


def check_out_folder(spec: ExperimentSpec, out: Path) -> None:
    """ConfigError if ``out`` holds another experiment's results (its summary.json names
    it): running ``spec`` there would replace that one's runs, policies and summary, and
    break a spec that starts from its policies."""
    # No summary ({}: a new or unfinished folder), or none this runner wrote: no name.
    other = _summary(out).get("experiment")
    if isinstance(other, str) and other != spec.name:
        raise ConfigError(f"--out {out}: holds the results of experiment {other!r}, not "
                          f"{spec.name!r}; running {spec.name!r} there would replace them: "
                          f"give it its own folder (results/{spec.name} by default)")


def plan_runs(spec: ExperimentSpec, out: Path
              ) -> tuple[dict[str, str], dict[str, RunResult], list[tuple[Method, int]]]:
    """What running ``spec`` into ``out`` does, checked before anything is played: each
    run's expected fingerprint, the runs already finished there (reused), and the
    (method, seed) runs left to play. A wrong opponent, a missing pool or a missing
    start policy of a run to play is a ConfigError now, not in a worker."""
    check_opponent(spec)
    check_pools(spec)
    check_out_folder(spec, out)
    expected = fingerprints(spec, out.parent)
    results = load_finished(spec, out, expected)
    todo = [(m, s) for m in spec.methods for s in spec.seeds
            if run_key(m.name, s) not in results]
    learner = spec.learner_config()
    problem = feature_count_problem(learner.n_features)
    if problem and any(m.team == "psp" for m in spec.methods):
        raise ConfigError(f"learning: {problem}")
    for m, s in todo:
        policy = start_policy(m, s, out.parent)
        if policy is not None:
            try:
                check_checkpoint(policy, feature_definition=FEATURE_DEFINITION,
                                 reset_estimator=m.reset_trace, config=learner)
            except ConfigError as exc:
                raise ConfigError(f"method {m.name}, seed {s}: {exc}") from None
    return expected, results, todo


def _make_match(spec: ExperimentSpec, method: Method, seed: int, results_root: Path) -> Match:
    cfg = load_sim_config()
    policy = start_policy(method, seed, results_root)
    learner = spec.learner_config() if method.team == "psp" else None
    pool = None if method.pool is None else config_dir() / method.pool

    def home(rng):
        return build_team(method.team, cfg, rng, pool=pool, policy=policy,
                          reset_trace=method.reset_trace, learning=learner)

    return Match(home, spec.opponent, cfg, seed)


def run_one(spec: ExperimentSpec, method: Method, seed: int, out: Path,
            progress: Callable[[str, int], None] | None = None) -> RunResult:
    """Play one run to the end, continuing after its checkpoint if there is one.

    A run continues by replaying its cycles from the start, not from a saved match: a
    pickled match is not the same match. pymunk keeps contact impulses from one step
    to the next and does not save them, so a restored world moves differently as soon
    as two bodies touch (a non-planning run restored at cycle 1800 scored 17 goals
    where the run itself scored 15). The replay is the run itself (the match is
    deterministic), and the checkpoint's digest of the match at that cycle checks it.
    """
    key = run_key(method.name, seed)
    fp = fingerprint(spec, method, seed, out.parent)
    ckpt = out / "checkpoints" / f"{key}.json"
    start = time.perf_counter()
    resume_at, expected = _read_checkpoint(ckpt, fp, spec.cycles)
    match = _make_match(spec, method, seed, out.parent)
    window = WindowedRate(spec.window_cycles)
    done = reported = 0
    while done < spec.cycles:
        state_now = match.step()
        done += 1
        closed = window.update(state_now.score[0]) is not None
        if done == resume_at and match_digest(match) != expected:
            raise ConfigError(f"{key}: the replay differs from the run checkpointed at "
                              f"cycle {done} ({ckpt}); delete it to start the run again")
        if closed and resume_at < done < spec.cycles:
            _atomic_write(ckpt, json.dumps({"fingerprint": fp, "done": done,
                                            "digest": match_digest(match)}).encode())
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
            path = own_policy_path(out, method.name, seed)
            path.parent.mkdir(parents=True, exist_ok=True)
            team.save_policy(path)
    result = RunResult(method.name, seed, spec.cycles, spec.window_cycles, window.rates,
                       list(match.referee.score), theta, decisions,
                       round(time.perf_counter() - start, 2), fp)
    save_result(out, result)
    ckpt.unlink(missing_ok=True)
    ckpt.with_suffix(".pkl").unlink(missing_ok=True)  # an earlier version's checkpoint
    return result


def match_digest(match: Match) -> str:
    """SHA-256 of a match's exact state: the world's (``state_digest``) and its play mode,
    the three random streams and the home team's learner (a checkpoint's check)."""
    h = hashlib.sha256()
    h.update(f"{state_digest(match.state)} {int(match.state.play_mode)}".encode())
    for rng in (match.referee.physics.rng, getattr(match.home, "rng", None),
                getattr(match.away, "rng", None)):
        h.update(repr(rng.bit_generator.state if rng is not None else None).encode())
    if isinstance(match.home, PlanningTeam):
        h.update(match.home.chooser.state_digest().encode())
    return h.hexdigest()


def _read_checkpoint(path: Path, fp: str, cycles: int) -> tuple[int, str]:
    """``(cycle, digest)`` of the checkpoint at ``path``: ``(0, "")`` when there is none
    or it is of other settings (the run is then played again). One that is not what
    this runner writes (edited, or from another program) is a ConfigError naming it:
    ignored, the run it claims to check would go unchecked."""
    def refuse(why: str) -> NoReturn:
        raise ConfigError(f"{path}: not a checkpoint of this run ({why}); delete it to "
                          f"play the run from its start")

    if not path.exists():
        return 0, ""
    saved = _json_object(path, refuse)
    if saved.get("fingerprint") != fp:
        return 0, ""
    done, digest = saved.get("done"), saved.get("digest")
    if not (isinstance(done, int) and not isinstance(done, bool) and 0 < done < cycles
            and isinstance(digest, str) and len(digest) == 64):
        refuse(f"done must be a cycle in 1..{cycles - 1}, digest a SHA-256")
    return done, digest


def _json_object(path: Path, refuse: Callable[[str], NoReturn]) -> dict[str, Any]:
    """The JSON object in file ``path``; ``refuse(why)`` if it is unreadable, not JSON
    or not an object (the run records' and checkpoints' first check)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        refuse(" ".join(str(exc).split()))
    if not isinstance(data, dict):
        refuse(f"a JSON {type(data).__name__}, not an object")
    return data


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


def fingerprints(spec: ExperimentSpec, results_root: Path) -> dict[str, str]:
    """Each run's fingerprint (by ``run_key``) under the code, config/ and the start
    policies in ``results_root`` as they are now."""
    out = {}
    for m in spec.methods:
        settings = method_settings(spec, m)  # loads the pool and config/ once per method
        for s in spec.seeds:
            out[run_key(m.name, s)] = _with_start_policy(settings, m, s, results_root)
    return out


def same_settings(stored: str, expected: str) -> bool:
    """Whether a stored run's fingerprint says it was played under ``expected``.

    A start policy that is no longer there (the folder of the spec that wrote it was
    removed) says nothing against the runs made from it, so they are kept as long as
    everything else that decides them is the same; a policy that is there and differs
    replays them.
    """
    if stored == expected:
        return True
    try:
        have, want = json.loads(stored), json.loads(expected)
    except (TypeError, ValueError):
        return False
    if "start_policy" not in want or want["start_policy"] is not None:
        return False  # no start policy, or one that is there: they differ in something else
    have.pop("start_policy", None)
    want.pop("start_policy")
    return have == want


def load_finished(spec: ExperimentSpec, out: Path,
                  expected: dict[str, str]) -> dict[str, RunResult]:
    """The runs of ``spec`` already finished in ``out`` whose fingerprint is the one
    ``expected`` holds for them (``fingerprints(spec, out.parent)``)."""
    found = {}
    for m in spec.methods:
        for seed in spec.seeds:
            key = run_key(m.name, seed)
            path = out / "runs" / f"{key}.json"
            if path.exists():
                data = _run_record(path)
                if same_settings(data.get("fingerprint"), expected[key]):
                    _check_run_values(path, data, spec, m, seed)
                    found[key] = RunResult(**data)
    return found


def _is_number(x: object) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _is_count(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and x >= 0


def _check_run_values(path: Path, data: dict[str, Any], spec: ExperimentSpec, method: Method,
                      seed: int) -> None:
    """ConfigError (as ``_run_record``'s) unless a record whose fingerprint is this run's
    holds what such a run gives: its method and seed, the spec's cycles and window, a
    finite rate per whole window, a score, and a finite theta of the learner's size
    (psp) or none. An edited value would otherwise go into the curves (a NaN rate made
    the table 'nan +- nan') or fail deep in numpy."""
    n_features = spec.learner_config().n_features
    problems = [
        (data["method"] == method.name and data["seed"] == seed,
         f"it is the record of {data['method']!r} seed {data['seed']!r}"),
        (data["cycles"] == spec.cycles and data["window_cycles"] == spec.window_cycles,
         f"{data['cycles']!r} cycles in windows of {data['window_cycles']!r}, where the "
         f"spec plays {spec.cycles} in windows of {spec.window_cycles}"),
        (len(data["rates"]) == spec.cycles // spec.window_cycles
         and all(_is_number(r) and r >= 0 for r in data["rates"]),
         f"rates must be {spec.cycles // spec.window_cycles} finite numbers >= 0"),
        (isinstance(data["score"], list) and len(data["score"]) == 2
         and all(_is_count(g) for g in data["score"]), "score must be two goal counts"),
        (data["theta"] is None if method.team != "psp" else
         isinstance(data["theta"], list) and len(data["theta"]) == n_features
         and all(_is_number(w) for w in data["theta"]),
         "theta must be none" if method.team != "psp" else
         f"theta must be {n_features} finite numbers"),
        (data["decisions"] is None or _is_count(data["decisions"]),
         "decisions must be none or a count"),
    ]
    for ok, why in problems:
        if not ok:
            raise ConfigError(f"{path}: not a finished run's record ({why}); delete it to "
                              f"play that run again")


_RUN_FIELDS = frozenset(f.name for f in fields(RunResult))


def _run_record(path: Path) -> dict[str, Any]:
    """A finished run's record as RunResult takes it; ConfigError (naming the file, and
    what to do) for one that is not: edited, cut short or from another program."""
    def refuse(why: str) -> NoReturn:
        raise ConfigError(f"{path}: not a finished run's record ({why}); delete it to play "
                          f"that run again")

    data = _json_object(path, refuse)
    missing, extra = sorted(_RUN_FIELDS - set(data)), sorted(set(data) - _RUN_FIELDS)
    if missing or extra:
        refuse("; ".join([f"missing {', '.join(missing)}"] * bool(missing)
                         + [f"unknown {', '.join(extra)}"] * bool(extra)))
    rates = data["rates"]
    if not isinstance(rates, list) or not all(
            isinstance(r, int | float) and not isinstance(r, bool) for r in rates):
        refuse("rates must be a list of numbers")
    return data


# --- parallel execution -----------------------------------------------------------------
_QUEUE: Any = None


_PID = "__pid__"  # a worker's first message on the queue: its process id


def _init_worker(queue: Any) -> None:
    """Ctrl-C reaches every process of the terminal's group; the parent alone handles
    it (it stops the workers), so a worker's current run is not cut short mid-step
    and no worker goes on to the next queued run."""
    global _QUEUE  # the worker process's one channel back to the parent
    _QUEUE = queue
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    queue.put((_PID, os.getpid()))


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
    expected, results, todo = plan_runs(spec, out)
    out.mkdir(parents=True, exist_ok=True)
    total = len(spec.methods) * len(spec.seeds) * spec.cycles
    if on_progress is not None:
        on_progress(len(results) * spec.cycles, total)
    if not todo:
        return results
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo)))
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    workers: set[int] = set()
    pool = ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_init_worker,
                               initargs=(queue,))
    try:
        pending = {pool.submit(_worker, spec, m, s, out) for m, s in todo}
        while pending:
            finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
            _drain(queue, on_progress, total, workers)
            for fut in finished:
                result = fut.result()
                results[run_key(result.method, result.seed)] = result
                if on_result is not None:
                    on_result(result)
        _drain(queue, on_progress, total, workers)
    except BaseException as exc:
        # Ctrl-C (or a failed run): no queued run starts, the running ones stop now.
        # Each keeps the checkpoint of its last window (written atomically), so running
        # the experiment again goes on from there. A second Ctrl-C must not cut this
        # short: the process is on its way out anyway.
        previous = None
        if isinstance(exc, KeyboardInterrupt):
            with contextlib.suppress(ValueError):  # not the main thread: leave it
                previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            pool.shutdown(wait=False, cancel_futures=True)
            _drain(queue, None, total, workers)
            for pid in workers:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, signal.SIGTERM)
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
        raise
    pool.shutdown(wait=True)
    with contextlib.suppress(OSError):  # every run finished: no checkpoint is left in it
        (out / "checkpoints").rmdir()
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
    changed = sorted(key for key, r in results.items()
                     if not same_settings(r.fingerprint, expected[key]))
    if changed:
        raise ConfigError(
            f"{spec.name}: config/ or the code changed while the experiment ran, so "
            f"{', '.join(changed)} played under other settings than the runs before; no "
            f"curves were written. Every run is saved with the settings it used: run "
            f"'psp-ros experiment' again to replay the others under the current ones.")


def _drain(queue: Any, on_progress: Callable[[int, int], None] | None, total: int,
           workers: set[int]) -> None:
    while True:
        try:
            key, n = queue.get_nowait()
        except (queue_module.Empty, OSError, ValueError):  # empty, or closed at shutdown
            return
        if key == _PID:
            workers.add(n)
        elif on_progress is not None:
            on_progress(n, total)
