"""The PSP team distributed: 11 player nodes, 11 learners, one headless learner's result.

A distributed lockstep match with ``home: psp`` plays the headless ``Match`` of the
same seed and learner settings bit for bit: the same score sequence and final world,
and every player's final theta (``float.hex``) and learner digest equal to the headless
learner's. While it runs, ``psp-ros team status`` sees the 11 learners agree.
"""

from __future__ import annotations

import json
import signal
import subprocess
from collections.abc import Callable

import pytest
from nodes_harness import (
    LEARNING,
    WorldWatcher,
    learning_psp,
    python_module,
    read_summary,
    wait_for,
)

from psp_ros.config import load_yaml
from psp_ros.experiments.match import Match
from psp_ros.ros.status import read_final_statuses
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary, summary_brief

CYCLES = 3000
SEED = 1
STOP_AFTER = 2000  # cycles before the match stopped by hand is stopped


def cli(env: dict[str, str], *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(python_module("psp_ros.cli.main", *args), env=env,
                          capture_output=True, text=True, timeout=timeout)


def headless_match(cycles: int = CYCLES) -> Match:
    cfg = load_sim_config()
    match = Match(learning_psp(cfg), "opp_a", cfg, SEED)
    match.run(cycles)
    return match


@pytest.mark.ros
def test_distributed_psp_equals_headless(launch: Callable, ros_env: dict[str, str]) -> None:
    # A generous lockstep time-out: any miss would (rightly) change the match.
    launcher, run_dir = launch("launcher", "--json", home="psp", away="opp_a", seed=SEED,
                               max_cycles=CYCLES, players_per_process=11,
                               lockstep_timeout=10.0, learning=LEARNING)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")

    status = cli(ros_env, "team", "status", "--timeout", "60", timeout=120)
    assert status.returncode == 0, status.stdout + status.stderr
    lines = status.stdout.strip().splitlines()
    assert lines[0].split()[:3] == ["unum", "decision", "plan"]
    assert [int(line.split()[0]) for line in lines[1:12]] == list(range(1, 12))
    assert lines[-1].startswith("11/11 players agree at decision ")

    assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    summary = read_summary(run_dir)
    match = headless_match()
    learner = match.home.chooser

    assert summary["time_over"] is True
    assert summary["misses"]["total"] == 0, summary["misses"]
    assert compared(summary) == compared(headless_summary(match))
    assert summary["goals"], "a match with no goal proves little: pick another seed"

    finals = read_final_statuses(run_dir)
    assert sorted(finals) == list(range(1, 12))
    theta_hex = [float(w).hex() for w in learner.theta]
    assert any(float(w) != 0.0 for w in learner.theta), "theta never moved: a weak check"
    for unum, final in finals.items():
        assert final.time_over is True and final.cycle == CYCLES, unum
        assert final.decision_index == learner.decisions, unum
        assert [w.hex() for w in final.theta] == theta_hex, unum
        assert final.digest == learner.state_digest(), unum

    out = launcher.output()
    assert f"11/11 players agree at decision {learner.decisions}: digest " \
           f"{learner.state_digest()[:12]}" in out
    assert f"theta at the end (cycle {CYCLES}): [" in out
    assert f"policies: {run_dir / 'policy_player_N.yaml'} (11 files)" in out
    for unum in range(1, 12):  # what --policy-in reads: the learner as it ended
        saved = load_yaml(run_dir / f"policy_player_{unum}.yaml")
        assert saved["state_digest"] == learner.state_digest(), unum
    png = run_dir / "goal_rate.png"
    assert f"goal-rate plot: {png}" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # --json: the last line is the record psp-ros match --json prints, the same match
    line = json.loads(out.strip().splitlines()[-1])
    assert line == summary_brief({**summary, "learner": line["learner"]})
    assert line["learner"] == {"decision_index": learner.decisions,
                               "digest": learner.state_digest(), "theta_hex": theta_hex}
    assert f"state digest: {summary['state_digest'][:16]} " in out


@pytest.mark.ros
def test_a_learning_match_stopped_by_hand_leaves_its_policies(
        launch: Callable, ros_env: dict[str, str]) -> None:
    watcher = WorldWatcher(int(ros_env["ROS_DOMAIN_ID"]))
    try:
        launcher, run_dir = launch(home="psp", away="opp_a", seed=SEED, max_cycles=0,
                                   players_per_process=11, learning=LEARNING)
        # 2,000 cycles of learning, however fast the machine
        wait_for(lambda: watcher.cycles and watcher.cycles[-1] >= STOP_AFTER, 120,
                 what=f"cycle {STOP_AFTER}")
        launcher.proc.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=60) == 128 + signal.SIGINT, launcher.output()[-3000:]
    finally:
        watcher.close()
    finals = read_final_statuses(run_dir)
    assert sorted(finals) == list(range(1, 12))
    # The headless match decides this often by then: the players did learn.
    decided = headless_match(STOP_AFTER).home.chooser.decisions
    assert decided > 0
    for unum, final in finals.items():
        assert final.time_over is False
        assert final.cycle >= STOP_AFTER and final.decision_index >= decided, final
        saved = load_yaml(run_dir / f"policy_player_{unum}.yaml")
        assert saved["state_digest"] == final.digest, unum  # the learner as it stopped
    assert "(11 files, each at its player's last cycle (stopped before TIME_OVER))" \
        in launcher.output()


@pytest.mark.ros
def test_team_status_without_a_match(ros_env: dict[str, str]) -> None:
    result = cli(ros_env, "team", "status", "--timeout", "1.5")
    assert result.returncode == 1, result.stdout + result.stderr  # nothing found
    assert "no PlanStatus on /psp/left/player_N/psp_status within 1.5 s" in result.stderr
    assert "home: psp" in result.stderr and "ROS_DOMAIN_ID" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.ros
def test_a_launch_too_short_for_an_update_says_so_and_theta_stays(launch: Callable) -> None:
    """config/match.yaml's learner settings (config/learning.yaml: update_every 3000,
    one step a cycle) and 1,500 cycles: no update, said once before the match, and
    every player ends with theta 0."""
    launcher, run_dir = launch(home="psp", away="opp_a", seed=SEED, max_cycles=1500,
                               players_per_process=11)
    assert launcher.wait(timeout=300) == 0, launcher.output()[-3000:]
    out = launcher.output()
    note = ("note: a match of 1,500 cycles is 1,500 learner steps, and theta is updated "
            "every 3,000 (update_every): the first update would come at step 3,000, so "
            "theta will not move and psp plays as planning without learning")
    assert out.count("note: ") == 1 and note in out, out[-3000:]
    assert "theta at the end (cycle 1500): [+0.000000, +0.000000, +0.000000]" in out, out
    statuses = read_final_statuses(run_dir)
    assert len(statuses) == 11 and all(not any(s.theta) for s in statuses.values())
