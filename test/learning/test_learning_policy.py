"""BoltzmannPolicy: hand-computed values, gradient vs finite differences, inverse CDF."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from psp_ros.learning.policy import BoltzmannPolicy

ONE_HOT = np.eye(3)
LN2, LN3 = math.log(2.0), math.log(3.0)


def test_probabilities_and_score_by_hand() -> None:
    # theta = (ln 2, ln 3, 0), f_i = e_i: weights exp(theta·f_i) = 2, 3, 1 (sum 6),
    # so mu = (1/3, 1/2, 1/6) and E_mu[f] = mu. Score of choice 1 = e_2 - mu
    # = (-1/3, 1/2, -1/6).
    policy = BoltzmannPolicy()
    theta = [LN2, LN3, 0.0]
    np.testing.assert_allclose(
        policy.probabilities(theta, ONE_HOT), [1 / 3, 1 / 2, 1 / 6], rtol=1e-15
    )
    np.testing.assert_allclose(
        policy.score(theta, ONE_HOT, 1), [-1 / 3, 1 / 2, -1 / 6], rtol=1e-15, atol=1e-16
    )


def test_temperature_by_hand() -> None:
    # T = 2 halves the logits: weights sqrt2, sqrt3, 1, sum 4.146264369941973,
    # mu = (0.341081377402109, 0.417737667700412, 0.241180954897479).
    # Score of choice 0 = (e_1 - mu) / T = (0.329459311298946, -0.208868833850206,
    # -0.120590477448740).
    policy = BoltzmannPolicy(temperature=2.0)
    theta = [LN2, LN3, 0.0]
    np.testing.assert_allclose(
        policy.probabilities(theta, ONE_HOT),
        [0.341081377402109, 0.417737667700412, 0.241180954897479],
        rtol=1e-13,
    )
    np.testing.assert_allclose(
        policy.score(theta, ONE_HOT, 0),
        [0.329459311298946, -0.208868833850206, -0.120590477448740],
        rtol=1e-13,
    )


def test_large_logits_are_stable() -> None:
    policy = BoltzmannPolicy()
    # exp(1000) overflows; after subtracting the max the weights are 1 and exp(-1000) = 0.
    probs = policy.probabilities([1000.0, 0.0, 0.0], [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(probs, [1.0, 0.0])
    # Equal huge logits: still exactly uniform.
    probs = policy.probabilities([1.0, 1.0, 1.0], np.full((4, 3), 1e5))
    np.testing.assert_array_equal(probs, [0.25] * 4)


def _reference_log_mu(theta: np.ndarray, features: np.ndarray, temperature: float) -> np.ndarray:
    """Vectorised log-softmax, written independently of the policy's loop."""
    logits = features @ theta / temperature
    top = logits.max()
    return logits - top - np.log(np.exp(logits - top).sum())


cases = st.tuples(
    st.integers(min_value=1, max_value=8),
    st.integers(min_value=0, max_value=2**32 - 1),
    st.sampled_from([0.5, 1.0, 3.0]),
)


@settings(max_examples=200, deadline=None)
@given(cases)
def test_loop_matches_vectorised_reference(case: tuple[int, int, float]) -> None:
    n, seed, temperature = case
    rng = np.random.default_rng(seed)
    theta = rng.normal(0.0, 2.0, 3)
    features = rng.uniform(-1.0, 1.0, (n, 3))
    policy = BoltzmannPolicy(temperature=temperature)
    mu = np.exp(_reference_log_mu(theta, features, temperature))
    np.testing.assert_allclose(policy.probabilities(theta, features), mu, rtol=1e-12)
    choice = int(rng.integers(n))
    expected = (features[choice] - mu @ features) / temperature
    np.testing.assert_allclose(
        policy.score(theta, features, choice), expected, rtol=1e-10, atol=1e-13
    )


@pytest.mark.parametrize("temperature", [1.0, 0.7])
@pytest.mark.parametrize("seed", range(5))
def test_score_matches_central_finite_differences(seed: int, temperature: float) -> None:
    rng = np.random.default_rng(seed)
    theta = rng.normal(0.0, 1.0, 3)
    features = rng.uniform(-1.0, 1.0, (5, 3))
    policy = BoltzmannPolicy(temperature=temperature)
    h = 1e-6
    for choice in range(5):
        numeric = np.empty(3)
        for k in range(3):
            step = np.zeros(3)
            step[k] = h
            up = math.log(policy.probabilities(theta + step, features)[choice])
            down = math.log(policy.probabilities(theta - step, features)[choice])
            numeric[k] = (up - down) / (2 * h)
        np.testing.assert_allclose(policy.score(theta, features, choice), numeric, atol=1e-8)


def test_sample_is_the_inverse_cdf() -> None:
    # mu = (1/3, 1/2, 1/6): CDF 1/3, 5/6, 1.
    policy = BoltzmannPolicy()
    theta = [LN2, LN3, 0.0]
    expected = {0.0: 0, 0.3333: 0, 0.3334: 1, 0.8333: 1, 0.8334: 2, 1.0 - 2.0**-53: 2}
    for u, choice in expected.items():
        assert policy.sample(theta, ONE_HOT, u) == choice, u
    # A fine grid of u reproduces mu to within one grid cell per plan.
    m = 6000
    counts = np.bincount([policy.sample(theta, ONE_HOT, (j + 0.5) / m) for j in range(m)])
    np.testing.assert_allclose(counts / m, [1 / 3, 1 / 2, 1 / 6], atol=1 / m)


def test_sample_never_picks_an_underflowed_plan() -> None:
    # Weights 1, 1, 1, exp(-1000) = 0: plan 3 has probability 0 and the largest u must
    # still land on plan 2.
    policy = BoltzmannPolicy()
    features = [[0.0, 0.0, 0.0]] * 3 + [[-1.0, 0.0, 0.0]]
    assert policy.sample([1000.0, 0.0, 0.0], features, 1.0 - 2.0**-53) == 2


def test_largest_u_times_total_stays_below_total() -> None:
    # choose() relies on fl(u * W) < W for u < 1 and W >= 1 (the sum of the weights).
    u = 1.0 - 2.0**-53
    rng = np.random.default_rng(0)
    totals = [
        *rng.uniform(1.0, 50.0, 10_000).tolist(),
        1.0,
        2.0,
        3.0,
        4.0,
        2.0**20,
        math.nextafter(2.0, 0.0),
        math.nextafter(4.0, 0.0),
    ]
    assert all(u * w < w for w in totals)


def test_one_active_plan_is_forced_with_zero_score() -> None:
    policy = BoltzmannPolicy()
    features = [[0.3, -2.0, 5.0]]
    theta = [1.5, -0.5, 2.0]
    np.testing.assert_array_equal(policy.probabilities(theta, features), [1.0])
    np.testing.assert_array_equal(policy.score(theta, features, 0), [0.0, 0.0, 0.0])
    assert {policy.sample(theta, features, u) for u in (0.0, 0.5, 0.999)} == {0}


@pytest.mark.parametrize(
    ("features", "message"),
    [
        ([[0.0, float("nan"), 0.0]], "active plan 0 are not finite"),
        ([[0.0, 0.0, 0.0], [float("inf"), 0.0, 0.0]], "active plan 1 are not finite"),
        ([[1e308, 1e308, 1e308]], "too large"),
        (np.zeros((0, 3)), "at least one active plan"),
        ([0.0, 0.0, 0.0], r"shape \(n, 3\)"),
        (np.zeros((2, 2)), r"shape \(n, 3\)"),
        ([[0.0, 0.0, 0.0], [0.0]], "numeric"),
        ([["a", "b", "c"]], "numeric"),
    ],
)
def test_bad_features_are_rejected(features: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        BoltzmannPolicy().probabilities([0.0, 0.0, 0.0], features)


def test_bad_arguments_are_rejected() -> None:
    policy = BoltzmannPolicy()
    with pytest.raises(ValueError, match="u must be in"):
        policy.sample([0.0] * 3, ONE_HOT, 1.0)
    with pytest.raises(ValueError, match="not an index"):
        policy.score([0.0] * 3, ONE_HOT, 3)
    with pytest.raises(ValueError, match="integer index"):
        policy.score([0.0] * 3, ONE_HOT, 1.0)
    with pytest.raises(ValueError, match="theta must have shape"):
        policy.probabilities([0.0, 0.0], ONE_HOT)
    with pytest.raises(ValueError, match="theta is not finite"):
        policy.probabilities([0.0, float("nan"), 0.0], ONE_HOT)
    with pytest.raises(ValueError, match="overflows"):
        policy.probabilities([1e300, 0.0, 0.0], [[1e10, 0.0, 0.0]])
    with pytest.raises(ValueError, match="temperature"):
        BoltzmannPolicy(temperature=0.0)
