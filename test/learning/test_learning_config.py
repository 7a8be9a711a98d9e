"""LearnerConfig: shipped defaults, validation naming the key, the bench script."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from psp_ros.config import ConfigError
from psp_ros.learning import bench
from psp_ros.learning.config import LearnerConfig, load_learner_config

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
