"""Checkpoints: bit-exact round trip, pool30 -> pool45 transfer, refusals."""

from __future__ import annotations

import dataclasses
import math
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import yaml

from psp_ros.config import ConfigError
from psp_ros.learning.agent import LearnerState, PSPLearner
from psp_ros.learning.checkpoint import PoolIdentity, load_checkpoint, save_checkpoint
from psp_ros.learning.config import LearnerConfig
from psp_ros.learning.gpomdp import EstimatorState

# The estimator tests count t in decisions, with the learner settings of that mode
# (config/learning.yaml now counts cycles).
DecisionConfig = partial(LearnerConfig, time_index="decision", step_size=50.0,
                         update_every=100, baseline_steps=0)

FEATURES = "psp-features/v1"
POOL30 = PoolIdentity("pool30", "sha256:30aa")
POOL45 = PoolIdentity("pool45", "sha256:45bb")


def _trained(config: LearnerConfig, decisions: int = 300, plans: int = 4) -> PSPLearner:
    rng = np.random.default_rng(0)
    learner = PSPLearner(config, seed=42)
    for _ in range(decisions):
        learner.decide(rng.uniform(-1.0, 1.0, (plans, 3)))
        learner.reward(float(rng.random() < 0.3))
    return learner  # mid-step: the last decision's reward is still pending


def _continue(learner: PSPLearner, plans: int) -> str:
    rng = np.random.default_rng(1)
    for _ in range(200):
        learner.decide(rng.uniform(-1.0, 1.0, (plans, 3)))
        learner.reward(float(rng.random() < 0.3))
    return learner.state_digest()


def test_round_trip_is_bit_exact_and_continues_identically(tmp_path: Path) -> None:
    config = DecisionConfig(update_every=10, step_size=1.0, max_theta_norm=8.0)
    learner = _trained(config)
    assert learner.snapshot().pending_score is not None
    path = tmp_path / "policy.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    assert [p.name for p in tmp_path.iterdir()] == ["policy.yaml"]
    loaded = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)
    assert not loaded.transferred
    assert loaded.pool == POOL30 and loaded.feature_definition == FEATURES
    twin = loaded.learner
    assert twin.config == config
    assert twin.snapshot() == learner.snapshot()
    assert twin.theta.tobytes() == learner.theta.tobytes()
    assert twin.state_digest() == learner.state_digest()
    assert _continue(twin, 4) == _continue(learner, 4)


def test_awkward_floats_round_trip(tmp_path: Path) -> None:
    # Values whose decimal form is long, subnormal, signed zero, or that PyYAML would
    # read as a string if written without a '.' (1e-05).
    awkward = (
        0.1,
        1 / 3,
        5e-324,
        -0.0,
        1e-05,
        1e22,
        -1.7976931348623157e308,
        math.nextafter(1.0, 2.0),
        2.0**-1074 * 3,
    )
    theta, z, delta = awkward[:3], awkward[3:6], awkward[6:]
    state = LearnerState(
        seed=2**64 - 1,
        decisions=12,
        estimator=EstimatorState(theta, z, delta, t=5, steps=11),
        pending_score=(0.7, -1e-300, 2.5e-310),
        pending_reward=0.30000000000000004,
    )
    learner = PSPLearner.restore(DecisionConfig(), state)
    path = tmp_path / "awkward.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    back = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES).learner.snapshot()
    assert back == state
    assert np.array(back.estimator.delta).tobytes() == np.array(delta).tobytes()
    assert math.copysign(1.0, back.estimator.z[0]) == -1.0  # -0.0 kept its sign


def test_pool30_policy_drives_pool45(tmp_path: Path) -> None:
    learner = _trained(DecisionConfig(update_every=10, step_size=1.0), plans=4)
    path = tmp_path / "pool30.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)

    kept = load_checkpoint(path, pool=POOL45, feature_definition=FEATURES)
    assert kept.transferred and kept.pool == POOL30
    assert kept.learner.snapshot() == learner.snapshot()

    fresh = load_checkpoint(path, pool=POOL45, feature_definition=FEATURES, reset_estimator=True)
    state = fresh.learner.snapshot()
    assert state.estimator.theta == learner.snapshot().estimator.theta
    assert state.estimator.z == state.estimator.delta == (0.0, 0.0, 0.0)
    assert (state.estimator.t, state.pending_score, state.pending_reward) == (0, None, 0.0)
    assert (state.decisions, state.estimator.steps) == (learner.decisions, learner.estimator.steps)
    # Same theta, so the same preferences over the new pool's (more) plans.
    features45 = np.random.default_rng(3).uniform(-1.0, 1.0, (9, 3))
    np.testing.assert_array_equal(
        fresh.learner.probabilities(features45), learner.probabilities(features45)
    )
    # It learns on over the larger pool: theta moves from the legacy one.
    _continue(fresh.learner, plans=9)
    assert fresh.learner.decisions == learner.decisions + 200
    assert fresh.learner.snapshot().estimator.theta != learner.snapshot().estimator.theta


def test_same_name_other_content_counts_as_transfer(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    save_checkpoint(path, _trained(DecisionConfig(), 20), pool=POOL30, feature_definition=FEATURES)
    edited = PoolIdentity("pool30", "sha256:other")
    assert load_checkpoint(path, pool=edited, feature_definition=FEATURES).transferred


def test_refusals(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    save_checkpoint(path, _trained(DecisionConfig(), 20), pool=POOL30, feature_definition=FEATURES)
    with pytest.raises(ConfigError, match=r"'psp-features/v1'.*'psp-features/v2'"):
        load_checkpoint(path, pool=POOL45, feature_definition="psp-features/v2")
    with pytest.raises(ConfigError, match="n_features is 2"):
        load_checkpoint(
            path,
            pool=POOL30,
            feature_definition=FEATURES,
            config=DecisionConfig(n_features=2, theta_init=(0.0, 0.0)),
        )
    cycle = LearnerConfig(time_index="cycle")
    with pytest.raises(ConfigError, match=r"time_index='decision', and this run's is 'cycle': "
                                          r"restart them \(--reset-trace for match"):
        load_checkpoint(path, pool=POOL30, feature_definition=FEATURES, config=cycle)
    loaded = load_checkpoint(
        path, pool=POOL30, feature_definition=FEATURES, config=cycle, reset_estimator=True
    )
    assert loaded.learner.config.time_index == "cycle"

    data = yaml.safe_load(path.read_text())
    data["state"]["estimator"]["theta"][0] += 1.0
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="state_digest"):
        load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)

    data["format"] = "something/else"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"not a psp_ros\.learning\.checkpoint/1 file"):
        load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)

    data["format"] = "psp_ros.learning.checkpoint/1"
    data["state"]["estimator"]["t"] = "three"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"state\.estimator\.t"):
        load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)


def test_config_override_keeps_theta(tmp_path: Path) -> None:
    learner = _trained(DecisionConfig(update_every=10, step_size=1.0))
    path = tmp_path / "p.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    new = dataclasses.replace(learner.config, step_size=0.1, theta_init=(9.0, 9.0, 9.0))
    loaded = load_checkpoint(path, pool=POOL45, feature_definition=FEATURES, config=new)
    assert loaded.learner.config.step_size == 0.1
    assert loaded.learner.theta.tobytes() == learner.theta.tobytes()


def test_baseline_round_trips_and_restarts_with_the_estimator(tmp_path: Path) -> None:
    config = LearnerConfig(update_every=50, trace_decay="decision", baseline_steps=100)
    learner = PSPLearner(config, seed=5)
    rng = np.random.default_rng(2)
    for cycle in range(400):
        if cycle % 7 == 0:
            learner.decide(rng.uniform(-1.0, 1.0, (3, 3)))
        learner.reward(float(cycle % 37 == 0))
    assert learner.estimator.baseline > 0.0
    path = tmp_path / "p.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    assert load_checkpoint(path, pool=POOL30, feature_definition=FEATURES).learner.snapshot() \
        == learner.snapshot()
    # A new opponent pays another goal rate: reset_estimator starts b afresh.
    fresh = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES, reset_estimator=True)
    state = fresh.learner.snapshot().estimator
    assert (state.baseline, state.baseline_n) == (0.0, 0)


def test_a_file_from_before_baselines_still_loads(tmp_path: Path) -> None:
    # Checkpoints written before trace_decay, baseline_steps and the baseline state
    # existed have none of those keys; their digest still verifies.
    learner = _trained(DecisionConfig(update_every=10, step_size=1.0))
    path = tmp_path / "old.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    data = yaml.safe_load(path.read_text())
    for key in ("trace_decay", "baseline_steps"):
        del data["config"][key]
    for key in ("baseline", "baseline_n"):
        del data["state"]["estimator"][key]
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    loaded = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)
    assert loaded.learner.snapshot() == learner.snapshot()


def test_a_new_seed_replaces_the_saved_draws_and_keeps_the_rest(tmp_path: Path) -> None:
    learner = _trained(DecisionConfig(update_every=10, step_size=1.0))
    path = tmp_path / "p.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    kept = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES).learner
    moved = load_checkpoint(path, pool=POOL30, feature_definition=FEATURES, seed=77).learner
    assert kept.snapshot().seed == learner.snapshot().seed != 77
    assert moved.snapshot() == dataclasses.replace(learner.snapshot(), seed=77)
    # The next choice draws u(77, k) instead of u(saved seed, k), at the same k.
    rows = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]])
    picks = {(a.decide(rows), b.decide(rows)) for a, b in (
        (load_checkpoint(path, pool=POOL30, feature_definition=FEATURES).learner,
         load_checkpoint(path, pool=POOL30, feature_definition=FEATURES, seed=s).learner)
        for s in range(40))}
    assert len({b for _, b in picks}) > 1 and len({a for a, _ in picks}) == 1


def test_an_edited_policy_is_refused_with_what_to_do_instead(tmp_path: Path) -> None:
    learner = _trained(DecisionConfig(update_every=10, step_size=1.0))
    path = tmp_path / "policy.yaml"
    save_checkpoint(path, learner, pool=POOL30, feature_definition=FEATURES)
    data = yaml.safe_load(path.read_text())
    data["state"]["estimator"]["theta"][0] += 0.1  # a hand edit of theta
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match=r"policy.yaml: state does not match state_digest "
                                          r"\(edited or corrupted\).*--theta=W1,W2,W3.*"
                                          r"theta_init"):
        load_checkpoint(path, pool=POOL30, feature_definition=FEATURES)
