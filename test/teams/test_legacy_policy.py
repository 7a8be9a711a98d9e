"""A psp team that starts from a legacy policy: theta (and the learner's state) come from
the file; the learner settings and the seed of the plan-choice draws are this run's."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from psp_ros.config import config_dir
from psp_ros.experiments.match import Match
from psp_ros.learning import load_learner_config
from psp_ros.sim.config import load_sim_config
from psp_ros.teams import build_team

CFG = load_sim_config()
DEFAULT = load_learner_config(config_dir() / "learning.yaml")


@pytest.fixture(scope="module")
def policy(tmp_path_factory) -> Path:
    """A policy learned for 2,000 cycles with settings unlike config/learning.yaml."""
    odd = dataclasses.replace(DEFAULT, step_size=DEFAULT.step_size / 7, update_every=500)
    match = Match(lambda rng: build_team("psp", CFG, rng, learning=odd), "opp_a", CFG, 3)
    match.run(2000)
    assert match.home.chooser.decisions > 0 and np.any(match.home.chooser.theta != 0.0)
    path = tmp_path_factory.mktemp("policy") / "theta.yaml"
    match.home.save_policy(path)
    return path


def test_without_learning_settings_it_learns_with_config_learning_yaml(policy) -> None:
    team = build_team("psp", CFG, np.random.default_rng(1), policy=policy)
    assert team.chooser.config == DEFAULT


def test_given_learning_settings_are_the_ones_it_learns_with(policy) -> None:
    mine = dataclasses.replace(DEFAULT, step_size=123.0)
    team = build_team("psp", CFG, np.random.default_rng(1), policy=policy, learning=mine)
    assert team.chooser.config.step_size == 123.0


def test_theta_and_the_decision_count_come_from_the_file(policy) -> None:
    state = yaml.safe_load(policy.read_text())["state"]
    for seed in (9, 10):
        loaded = build_team("psp", CFG, np.random.default_rng(seed), policy=policy).chooser
        assert [float.hex(w) for w in loaded.theta] == \
            [float.hex(float(w)) for w in state["estimator"]["theta"]]
        assert loaded.decisions == state["decisions"] > 0


def test_each_run_s_seed_draws_its_own_plan_choices(policy) -> None:
    """Runs from one policy with other seeds must not share their draws (their spread
    would understate the between-seed variance); the same seed gives the same ones."""
    one, again, two = (build_team("psp", CFG, np.random.default_rng(s), policy=policy)
                       for s in (1, 1, 2))
    assert one.chooser.snapshot().seed == one.seed
    assert two.chooser.snapshot().seed == two.seed != one.seed
    assert again.chooser.snapshot() == one.chooser.snapshot()
