"""LearnerConfig: shipped defaults, validation naming the key, the bench script."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from psp_ros.config import ConfigError
from psp_ros.learning import bench
from psp_ros.learning.config import (
    LearnerConfig,
    load_learner_config,
    theta_stays_note,
    theta_updates,
)
from psp_ros.learning.gpomdp import GPOMDP, EstimatorState

SHIPPED = Path(__file__).resolve().parents[2] / "config" / "learning.yaml"


def test_shipped_file_holds_the_defaults() -> None:
    assert load_learner_config(SHIPPED) == LearnerConfig()


def test_load_from_file_and_mapping(tmp_path: Path) -> None:
    path = tmp_path / "learning.yaml"
    path.write_text("gamma: 0.5\ntheta_init: [1, 2, 3]\nmax_theta_norm: 4\n")
    config = load_learner_config(path)
    assert (config.gamma, config.theta_init, config.max_theta_norm) == (0.5, (1.0, 2.0, 3.0), 4.0)
    assert load_learner_config({"update_every": 0}).steps_per_update == 1
    assert load_learner_config({"update_every": 1}).steps_per_update == 1
    assert load_learner_config({"update_every": 30}).steps_per_update == 30


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("gamma", 1.0),
        ("gamma", -0.1),
        ("gamma", "high"),
        ("step_size", 0.0),
        ("update_every", -1),
        ("update_every", 2.5),
        ("time_index", "cycles"),
        ("trace_decay", "cycle"),
        ("baseline_steps", -1),
        ("baseline_steps", 1.5),
        ("temperature", 0.0),
        ("theta_init", [0.0, 0.0]),
        ("n_features", 0),
        ("max_theta_norm", 0.0),
        ("reset_delta_after_update", "yes"),
    ],
)
def test_invalid_values_name_the_key(key: str, value: object) -> None:
    with pytest.raises(ConfigError, match=key):
        load_learner_config({key: value})


def test_unknown_key_suggests_the_right_one(tmp_path: Path) -> None:
    path = tmp_path / "learning.yaml"
    path.write_text("gama: 0.9\n")
    with pytest.raises(ConfigError, match=r"learning\.yaml.*'gama'.*did you mean 'gamma'"):
        load_learner_config(path)


def test_bench_prints_json_last(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--decisions", "2000", "--plans", "5"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result["decisions"] == 2000 and result["plans"] == 5
    assert result["decisions_per_s"] > 0


# Theta updates in a match, counted as the learner counts its steps: one a cycle, an
# update at every multiple of update_every, a legacy policy's steps first. By hand:
# (cycles, steps before, update_every, updates).
UPDATES = [
    (1500, 0, 3000, 0),     # launch config/match.yaml --max-cycles 1500, home psp
    (3000, 0, 3000, 1),
    (1800, 0, 3000, 0),     # a short fig5 run ...
    (1200, 1800, 3000, 1),  # ... and a run from its policy: steps 1801..3000
    (1199, 1800, 3000, 0),  # steps 1801..2999
    (1800, 1800, 3000, 1),  # the short chained fig6 run of issue 31
    (1500, 0, 300, 5),
    (10, 295, 300, 1),
    (7, 0, 0, 7),           # 0: online, every step
]


@pytest.mark.parametrize(("cycles", "before", "every", "updates"), UPDATES)
def test_theta_updates_count_the_learner_s_steps(cycles: int, before: int, every: int,
                                                 updates: int) -> None:
    config = LearnerConfig(update_every=every)
    assert theta_updates(config, cycles, before) == updates
    # the estimator itself, stepped once a cycle from a state of ``before`` steps
    zeros = (0.0,) * config.n_features
    gpomdp = GPOMDP(config, EstimatorState(zeros, zeros, zeros, 0, before))
    assert sum(gpomdp.step_without_choice(0.0) for _ in range(cycles)) == updates


def test_the_note_says_when_theta_cannot_move_and_only_then() -> None:
    config = LearnerConfig(update_every=3000)
    assert theta_stays_note(config, 1500) == (
        "a match of 1,500 cycles is 1,500 learner steps, and theta is updated every 3,000 "
        "(update_every): the first update would come at step 3,000, so theta will not move "
        "and psp plays as planning without learning")
    assert theta_stays_note(config, 1199, 1800, what="a run") == (
        "a run of 1,199 cycles is 1,199 learner steps after the legacy policy's 1,800, and "
        "theta is updated every 3,000 (update_every): the first update would come at step "
        "3,000, so theta will not move and psp plays as planning without learning")
    assert theta_stays_note(config, 1200, 1800) is None
    # steps that are decisions: a count of cycles cannot tell
    assert theta_stays_note(LearnerConfig(update_every=3000, time_index="decision"), 10) \
        is None
