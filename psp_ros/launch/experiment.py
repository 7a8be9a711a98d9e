"""Running an experiment spec on the ROS graph (``psp-ros experiment --mode distributed``).

Each (method, seed) run is one distributed lockstep match started by the launcher:
the referee node, the player nodes (each its own rclpy node with its own learner) and
the opponent node. The runs go one after another (a match is already 3 or 13
processes on 2 cores), and each leaves its whole run folder, logs included, in
``<out>/distributed/<method>_seed<k>/``.

What a run yields is exactly what the headless runner writes (``runs/*.json``, the
policies), built from what the nodes leave behind: the referee's summary (the cycle
of every goal gives the windowed rates) and the players' final status and policy
files. So ``curves.csv`` of both modes can be compared line for line, and a finished
run of one mode is reused by the other (the lockstep match is the headless one, bit
for bit). There is no checkpoint inside a distributed run: one that was stopped
starts again from its first cycle.
"""

from __future__ import annotations

import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from psp_ros.config import config_dir
from psp_ros.experiments.metrics import rates_from_goals
from psp_ros.experiments.runner import (
    RunResult,
    fingerprint,
    own_policy_path,
    plan_runs,
    refuse_mixed_settings,
    run_key,
    save_result,
    start_policy,
)
from psp_ros.experiments.spec import DEFAULT_PLAYERS_PER_PROCESS, ExperimentSpec, Method
from psp_ros.launch.config import MatchLaunchConfig, check_config
from psp_ros.launch.report import final_agreement
from psp_ros.launch.supervisor import Launcher

# A lockstep miss would change the match; the wait only matters if a node stalls.
LOCKSTEP_TIMEOUT_S = 10.0


class DistributedRunError(RuntimeError):
    """A distributed run did not reach TIME_OVER with every learner in agreement."""


def launch_config(spec: ExperimentSpec, method: Method, seed: int, results_root: Path,
                  players_per_process: int = DEFAULT_PLAYERS_PER_PROCESS,
                  ros_domain_id: int | None = None) -> MatchLaunchConfig:
    """The launcher's match config for one run of ``spec`` (as the headless run builds it)."""
    policy = start_policy(method, seed, results_root)
    return MatchLaunchConfig(
        seed=seed, home=method.team, away=spec.opponent, max_cycles=spec.cycles,
        lockstep_timeout=LOCKSTEP_TIMEOUT_S, players_per_process=players_per_process,
        pool=str(config_dir() / method.pool) if method.pool is not None else None,
        # The headless runner gives psp config/learning.yaml with the spec's overrides.
        learning=dict(spec.learning) if method.team == "psp" else None,
        policy_in=str(policy) if policy is not None else None,
        reset_trace=method.reset_trace and policy is not None,
        plot_window=spec.window_minutes * 60,  # the run folder's goal_rate.png
        ros_domain_id=ros_domain_id)


def run_one_distributed(spec: ExperimentSpec, method: Method, seed: int, out: Path,
                        players_per_process: int = DEFAULT_PLAYERS_PER_PROCESS,
                        ros_domain_id: int | None = None,
                        status_stream: TextIO | None = sys.stderr) -> RunResult:
    """Play one run as a distributed match; its RunResult (also written to ``runs/``)."""
    from psp_ros.ros.player_node import policy_path as player_policy_path

    key = run_key(method.name, seed)
    run_dir = out / "distributed" / key
    if run_dir.exists():
        shutil.rmtree(run_dir)  # a stopped run starts again from its first cycle
    run_dir.mkdir(parents=True)
    cfg = launch_config(spec, method, seed, out.parent, players_per_process, ros_domain_id)
    check_config(cfg)
    fp = fingerprint(spec, method, seed, out.parent)  # the settings the nodes read as they start
    start = time.perf_counter()
    log_path = run_dir / "launcher.txt"
    with log_path.open("w") as log:
        launcher = Launcher(cfg, run_dir, out=log, status_stream=status_stream)
        code, summary = launcher.run()
    if code != 0 or summary is None or not summary.get("time_over"):
        raise DistributedRunError(f"{key}: the distributed match failed (exit code {code}); "
                                  f"see {log_path} and the node logs beside it")
    if summary["cycles"] != spec.cycles:
        raise DistributedRunError(f"{key}: the match ran {summary['cycles']} cycles, "
                                  f"not {spec.cycles}; see {log_path}")
    misses = summary.get("misses", {}).get("total", 0)
    if misses:
        raise DistributedRunError(f"{key}: {misses} lockstep misses (nodes did not answer "
                                  f"in {LOCKSTEP_TIMEOUT_S} s), so the run is not the "
                                  f"spec's match; see {log_path}")
    goals = [c for c, side in summary["goals"] if side == "left"]
    rates = rates_from_goals(goals, spec.cycles, spec.window_cycles)
    theta = decisions = None
    agreement = final_agreement(launcher)
    if agreement is not None:
        if not agreement.agree:
            raise DistributedRunError(f"{key}: the players' learners disagree at the end "
                                      f"({agreement.text()}); see {run_dir}")
        first = min(agreement.statuses)
        status = agreement.statuses[first]
        decisions = status.decision_index
        if method.team == "psp":
            theta = list(status.theta)  # exact: a final status reads theta_hex
            saved = player_policy_path(run_dir, first)
            if not saved.exists():
                raise DistributedRunError(f"{key}: player {first} left no policy ({saved})")
            target = own_policy_path(out, method.name, seed)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(saved, target)
    result = RunResult(method.name, seed, spec.cycles, spec.window_cycles, rates,
                       list(summary["score"]), theta, decisions,
                       round(time.perf_counter() - start, 2), fp)
    save_result(out, result)
    return result


def run_experiment_distributed(
        spec: ExperimentSpec, out: Path, players_per_process: int = DEFAULT_PLAYERS_PER_PROCESS,
        ros_domain_id: int | None = None,
        on_start: Callable[[Method, int, int, int], None] | None = None,
        on_result: Callable[[RunResult], None] | None = None,
        status_stream: TextIO | None = sys.stderr) -> dict[str, RunResult]:
    """Every unfinished (method, seed) of ``spec``, one distributed match after another.

    on_start(method, seed, index, count) announces a run; on_result(result) reports it.
    """
    expected, results, todo = plan_runs(spec, out)  # mistakes now, not after hours
    out.mkdir(parents=True, exist_ok=True)
    for i, (m, s) in enumerate(todo, start=1):
        if on_start is not None:
            on_start(m, s, i, len(todo))
        result = run_one_distributed(spec, m, s, out, players_per_process, ros_domain_id,
                                     status_stream)
        results[run_key(m.name, s)] = result
        if on_result is not None:
            on_result(result)
    refuse_mixed_settings(spec, results, expected)  # as the headless runner does
    return results
