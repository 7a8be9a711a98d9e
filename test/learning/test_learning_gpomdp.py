"""GPOMDP (eq. (5)): hand-computed steps, update schedule, cap, digest, unbiasedness."""

from __future__ import annotations

import dataclasses
from functools import partial

import numpy as np
import pytest

from psp_ros.learning.config import LearnerConfig
from psp_ros.learning.gpomdp import GPOMDP, EstimatorState
from psp_ros.learning.policy import BoltzmannPolicy

# Eq. (5) as printed: z decays every step and R(U_t) has no baseline (the shipped
# config adds both; their own tests are below).
Eq5Config = partial(LearnerConfig, trace_decay="step", baseline_steps=0)


def test_three_steps_by_hand() -> None:
    # gamma = 0.5, alpha = 0.5, K = 3, theta = 0 (uniform choice) until the update.
    # Step 0: plans e1, e3; choice 1 (e3). E f = (.5, 0, .5), score s0 = (-.5, 0, .5).
    #   Reward that followed: R0 = 1.
    #   z1 = 0.5*0 + s0 = (-.5, 0, .5);  Delta1 = 0 + (1*z1 - 0)/1 = (-.5, 0, .5)
    # Step 1: plans e1, e2, e3, 0; choice 0 (e1). E f = (.25, .25, .25),
    #   s1 = (.75, -.25, -.25). R1 = 0.
    #   z2 = 0.5*z1 + s1 = (.5, -.25, 0);  Delta2 = Delta1 + (0 - Delta1)/2 = (-.25, 0, .25)
    # Step 2: plans (0,1,1), (0,0,1); choice 0. E f = (0, .5, 1), s2 = (0, .5, 0). R2 = 2.
    #   z3 = 0.5*z2 + s2 = (.25, .375, 0)
    #   Delta3 = Delta2 + (2*z3 - Delta2)/3 = (-.25 + .75/3, .75/3, .25 - .25/3)
    #          = (0, .25, 1/6)
    # Third step -> update: theta = 0 + 0.5*Delta3 = (0, .125, 1/12); Delta, t restart.
    config = Eq5Config(gamma=0.5, step_size=0.5, update_every=3)
    policy = BoltzmannPolicy()
    est = GPOMDP(config)
    steps = [
        ([[1, 0, 0], [0, 0, 1]], 1, 1.0),
        ([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]], 0, 0.0),
        ([[0, 1, 1], [0, 0, 1]], 0, 2.0),
    ]
    expected_z = [(-0.5, 0.0, 0.5), (0.5, -0.25, 0.0), (0.25, 0.375, 0.0)]
    expected_delta = [(-0.5, 0.0, 0.5), (-0.25, 0.0, 0.25)]
    for i, (features, choice, reward) in enumerate(steps):
        score = policy.score(est.theta, features, choice).tolist()
        updated = est.step(score, reward)
        np.testing.assert_array_equal(est.z, expected_z[i])
        if i < 2:
            assert not updated
            np.testing.assert_array_equal(est.delta, expected_delta[i])
            np.testing.assert_array_equal(est.theta, [0.0, 0.0, 0.0])
            assert est.t == i + 1
    assert updated
    np.testing.assert_allclose(est.theta, [0.0, 0.125, 1 / 12], rtol=1e-15)
    np.testing.assert_array_equal(est.delta, [0.0, 0.0, 0.0])
    assert (est.t, est.steps) == (0, 3)


def test_online_update_is_alpha_reward_trace() -> None:
    # K = 1 with reset: every step theta += alpha * R_t z_{t+1} (OLPOMDP).
    # gamma = .5, alpha = .25. s0 = (1, 0, 0), R0 = 2: z1 = (1, 0, 0), theta = (.5, 0, 0).
    # s1 = (0, -1, 0), R1 = 1: z2 = (.5, -1, 0), theta = (.5 + .125, -.25, 0).
    for k in (0, 1):
        est = GPOMDP(Eq5Config(gamma=0.5, step_size=0.25, update_every=k))
        assert est.step([1.0, 0.0, 0.0], 2.0)
        np.testing.assert_array_equal(est.theta, [0.5, 0.0, 0.0])
        assert est.step([0.0, -1.0, 0.0], 1.0)
        np.testing.assert_array_equal(est.theta, [0.625, -0.25, 0.0])
        assert est.t == 0


def test_without_reset_delta_keeps_averaging() -> None:
    # gamma = 0, alpha = 1, K = 1, no reset. R z = (2, 0, 0) then (0, 4, 0):
    # Delta1 = (2, 0, 0), theta = (2, 0, 0); Delta2 = Delta1 + ((0,4,0) - Delta1)/2
    # = (1, 2, 0), theta = (3, 2, 0).
    config = Eq5Config(gamma=0.0, step_size=1.0, update_every=1, reset_delta_after_update=False)
    est = GPOMDP(config)
    est.step([1.0, 0.0, 0.0], 2.0)
    est.step([0.0, 2.0, 0.0], 2.0)
    np.testing.assert_array_equal(est.delta, [1.0, 2.0, 0.0])
    np.testing.assert_array_equal(est.theta, [3.0, 2.0, 0.0])
    assert est.t == est.steps == 2


def test_max_theta_norm_rescales_onto_the_ball() -> None:
    # theta = alpha * R z = (3, 4, 0), norm 5 > cap 2.5 -> (1.5, 2, 0).
    config = Eq5Config(gamma=0.0, step_size=1.0, update_every=1, max_theta_norm=2.5)
    est = GPOMDP(config)
    est.step([3.0, 4.0, 0.0], 1.0)
    np.testing.assert_allclose(est.theta, [1.5, 2.0, 0.0], rtol=1e-15)
    est.step([0.0, 0.0, 0.5], 1.0)  # (1.5, 2, .5) has norm sqrt(6.5) > 2.5: rescaled again
    assert np.linalg.norm(est.theta) == pytest.approx(2.5, rel=1e-15)


def test_reset_trace_and_step_validation() -> None:
    est = GPOMDP(Eq5Config(update_every=100))
    est.step([1.0, 2.0, 3.0], 1.0)
    est.reset_trace()
    np.testing.assert_array_equal(est.z, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(est.delta, [1.0, 2.0, 3.0])
    assert (est.t, est.steps) == (1, 1)
    with pytest.raises(ValueError, match="score must have 3 values"):
        est.step([1.0, 2.0], 0.0)
    with pytest.raises(ValueError, match="reward must be finite"):
        est.step([1.0, 2.0, 3.0], float("nan"))


def test_digest_is_exact_and_restorable() -> None:
    config = Eq5Config(update_every=2)
    est = GPOMDP(config)
    for i in range(5):
        est.step([0.1 * i, -0.2, 0.3], float(i % 2))
    state = est.snapshot()
    restored = GPOMDP(config, state)
    assert restored.state_digest() == est.state_digest()
    assert restored.theta.tobytes() == est.theta.tobytes()
    # A one-ulp change in any field, or a counter change, changes the digest.
    bumped = (np.nextafter(state.z[0], 1.0), *state.z[1:])
    variants = [
        dataclasses.replace(state, z=bumped),
        dataclasses.replace(state, t=state.t + 1, steps=state.steps + 1),
        dataclasses.replace(state, steps=state.steps + 1),
    ]
    digests = {GPOMDP(config, v).state_digest() for v in variants} | {est.state_digest()}
    assert len(digests) == 4


@pytest.mark.parametrize(("gamma", "tolerance"), [(0.0, 0.003), (0.9, 0.02)])
def test_delta_estimates_the_true_gradient(gamma: float, tolerance: float) -> None:
    # A bandit with fixed theta (no update within the run): E[R_t z_{t+1}] = grad J
    # for any gamma, with J = sum_i mu_i p_i and grad J = sum_i mu_i p_i (f_i - E f).
    # Over 20 seeds at n = 40 000 the error of Delta had sd 0.0013 (gamma 0) and 0.0103
    # (gamma 0.9: the trace correlates successive terms); at n = 200 000 that is 0.0006
    # and 0.0046, so the tolerances are 4-5 sd.
    # Pairing R_t with the wrong trace (e.g. z_t) makes Delta ~ 0 at gamma = 0.
    n = 200_000
    policy = BoltzmannPolicy()
    theta = np.array([0.4, -0.3, 0.2])
    features = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.2, 0.2, 1.0]])
    p = np.array([0.2, 0.5, 0.8])
    mu = policy.probabilities(theta, features)
    true_grad = (mu * p) @ (features - mu @ features)
    assert np.abs(true_grad).max() > 4.5 * tolerance  # the check is not vacuous
    scores = [policy.score(theta, features, k).tolist() for k in range(3)]
    rng = np.random.default_rng(7)
    choices = np.searchsorted(np.cumsum(mu), rng.random(n), side="right").tolist()
    rewards = (rng.random(n) < p[choices]).astype(float).tolist()
    est = GPOMDP(Eq5Config(gamma=gamma, update_every=n + 1, theta_init=tuple(theta)))
    for choice, reward in zip(choices, rewards, strict=True):
        est.step(scores[choice], reward)
    np.testing.assert_array_equal(est.theta, theta)
    np.testing.assert_allclose(est.delta, true_grad, atol=tolerance)


def test_state_validation() -> None:
    with pytest.raises(ValueError, match="same length"):
        EstimatorState((0.0,) * 3, (0.0,) * 2, (0.0,) * 3, 0, 0)
    with pytest.raises(ValueError, match="t <= steps"):
        EstimatorState((0.0,) * 3, (0.0,) * 3, (0.0,) * 3, 2, 1)
    with pytest.raises(ValueError, match="n_features is 3"):
        GPOMDP(LearnerConfig(), EstimatorState((0.0,) * 2, (0.0,) * 2, (0.0,) * 2, 0, 0))


def test_step_without_decay_keeps_the_trace() -> None:
    # gamma = .5. Step 0 decays: z1 = .5*0 + (1, 0, 0). Step 1 without decay:
    # z2 = z1 + (0, 1, 0) = (1, 1, 0). Step 2 decays again: z3 = .5*z2 + 0 = (.5, .5, 0).
    est = GPOMDP(Eq5Config(gamma=0.5, update_every=100))
    est.step([1.0, 0.0, 0.0], 0.0)
    est.step([0.0, 1.0, 0.0], 0.0, decay=False)
    np.testing.assert_array_equal(est.z, [1.0, 1.0, 0.0])
    est.step([0.0, 0.0, 0.0], 0.0)
    np.testing.assert_array_equal(est.z, [0.5, 0.5, 0.0])


def test_baseline_is_the_mean_of_earlier_rewards_then_exponential() -> None:
    # baseline_steps = 2, gamma = 0 (z = the step's score), K large (no update).
    # Rewards 1, 3, 0, 4 with scores (1,0,0), (0,1,0), (0,0,1), (1,1,0):
    #   step 0: b = 0 before, r - b = 1;  b <- 0 + (1 - 0)/1 = 1
    #   step 1: r - b = 3 - 1 = 2;         b <- 1 + (3 - 1)/2 = 2
    #   step 2: r - b = 0 - 2 = -2;        b <- 2 + (0 - 2)/2 = 1   (rate 1/2 from now on)
    #   step 3: r - b = 4 - 1 = 3;         b <- 1 + (4 - 1)/2 = 2.5
    # Delta = mean of (r - b) z = ((1,0,0) + (0,2,0) + (0,0,-2) + (3,3,0)) / 4 = (1, 1.25, -.5)
    est = GPOMDP(LearnerConfig(gamma=0.0, update_every=100, baseline_steps=2))
    scores = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 0.0]]
    baselines = []
    for score, reward in zip(scores, [1.0, 3.0, 0.0, 4.0], strict=True):
        est.step(score, reward)
        baselines.append(est.baseline)
    assert baselines == [1.0, 2.0, 1.0, 2.5]
    np.testing.assert_array_equal(est.delta, [1.0, 1.25, -0.5])
    state = est.snapshot()
    assert (state.baseline, state.baseline_n) == (2.5, 4)
    # The baseline survives a snapshot and enters the digest.
    again = GPOMDP(est.config, state)
    assert again.state_digest() == est.state_digest()
    assert again.baseline == 2.5
    assert dataclasses.replace(state, baseline=2.0).pack() != state.pack()


def test_a_state_without_baseline_packs_as_before_baselines_existed() -> None:
    # Checkpoints saved before the baseline fields existed keep their digest.
    state = EstimatorState((1.0, 2.0, 3.0), (0.5,) * 3, (0.25,) * 3, 2, 7)
    assert len(state.pack()) == 9 * 8 + 2 * 8
    with_b = dataclasses.replace(state, baseline=0.1, baseline_n=3)
    assert with_b.pack()[: 11 * 8] == state.pack()
    assert len(with_b.pack()) == 13 * 8


@pytest.mark.parametrize("decay", [True, False])
def test_a_step_without_choice_is_a_step_with_a_zero_score_bit_for_bit(decay: bool) -> None:
    # The learner takes step_without_choice every cycle without a decision; it must be
    # step([0, 0, 0], ...) exactly, -0.0 in the trace included (0.0 is added to it).
    cfg = LearnerConfig(gamma=0.95, step_size=0.5, update_every=7, baseline_steps=4)
    start = EstimatorState((0.25, -1.0, 2.0), (-0.0, 0.0, 0.3), (0.0, -0.0, 0.1), 2, 2)
    a, b = GPOMDP(cfg, start), GPOMDP(cfg, start)
    rewards = [0.0, 1.0, 0.0, -0.0, 0.0, 2.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0]
    moved = 0
    for k, r in enumerate(rewards):
        if k % 5 == 3:  # a decision now and then puts a score into both traces
            assert a.step((0.5, -0.25, 0.0), r, decay) == b.step((0.5, -0.25, 0.0), r, decay)
            continue
        moved_a = a.step([0.0, 0.0, 0.0], r, decay)
        assert moved_a == b.step_without_choice(r, decay)
        moved += moved_a
        assert a.snapshot().pack() == b.snapshot().pack()
    assert moved >= 1  # theta moved during the run: the update path was compared too
    with pytest.raises(ValueError, match="finite"):
        b.step_without_choice(float("nan"))
    assert a.snapshot().pack() == b.snapshot().pack()  # a refused reward changes nothing
