"""PSPLearner: call order, reward attribution, agreement of 11 agents, learning."""

from __future__ import annotations

import os
import subprocess
import sys
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from psp_ros.learning.agent import PSPLearner, decision_uniform
from psp_ros.learning.config import LearnerConfig
from psp_ros.learning.gpomdp import GPOMDP
from psp_ros.learning.policy import BoltzmannPolicy

# The estimator tests count t in decisions, with the learner settings of that mode
# (config/learning.yaml now counts cycles).
DecisionConfig = partial(LearnerConfig, time_index="decision", step_size=50.0,
                         update_every=100, baseline_steps=0)

REPO = Path(__file__).resolve().parents[2]
TWO_PLANS = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]


def _score(choice: int) -> np.ndarray:
    # theta = 0 on TWO_PLANS: mu = (.5, .5), E f = (.5, 0, 0), score = f_c - E f.
    return np.array([0.5 if choice == 0 else -0.5, 0.0, 0.0])


def test_stream_is_pinned() -> None:
    # U(seed, k) is part of the protocol between agents and of every saved run:
    # changing it silently breaks agreement across versions.
    assert decision_uniform(0, 0) == 0.34358911463609587
    assert decision_uniform(0, 1) == 0.7467527570272703
    assert decision_uniform(2**64 - 1, 2**64 - 1) == 0.2474980074725075


def test_stream_looks_uniform_and_independent() -> None:
    n = 100_000
    u = np.array([decision_uniform(12345, k) for k in range(n)])
    assert u.min() >= 0.0 and u.max() < 1.0
    counts = np.bincount((u * 20).astype(int), minlength=20)
    chi2 = ((counts - n / 20) ** 2 / (n / 20)).sum()
    assert chi2 < 43.8  # 99.9% quantile of chi-square with 19 degrees of freedom
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 0.015  # consecutive draws
    other = np.array([decision_uniform(12346, k) for k in range(n)])
    assert abs(np.corrcoef(u, other)[0, 1]) < 0.015  # neighbouring seeds


def test_decision_mode_reward_attribution_by_hand() -> None:
    # gamma = .5, no update. A reward before the first decision follows no choice:
    # dropped. Decision 0 (choice c0), rewards 1 + 2 -> R0 = 3. Decision 1 (c1),
    # reward 0 -> R1 = 0, folded in by end_episode.
    #   z1 = s(c0);               Delta1 = R0 z1 = 3 s(c0)
    #   z2 = .5 s(c0) + s(c1);    Delta2 = Delta1 + (0 - Delta1)/2 = 1.5 s(c0)
    # end_episode then zeroes z. A reward after it is dropped again.
    learner = PSPLearner(DecisionConfig(gamma=0.5, update_every=1000), seed=3)
    learner.reward(5.0)
    c0 = learner.decide(TWO_PLANS)
    learner.reward(1.0)
    learner.reward(2.0)
    assert learner.estimator.steps == 0  # the step closes at the next decision
    c1 = learner.decide(TWO_PLANS)
    np.testing.assert_array_equal(learner.estimator.z, _score(c0))
    np.testing.assert_array_equal(learner.estimator.delta, 3 * _score(c0))
    learner.reward(0.0)
    learner.end_episode()
    learner.reward(7.0)
    est = learner.estimator
    np.testing.assert_array_equal(est.delta, 1.5 * _score(c0))
    np.testing.assert_array_equal(est.z, [0.0, 0.0, 0.0])
    assert (est.t, est.steps, learner.decisions) == (2, 2, 2)
    # the second decision drew u_1 = 0.016 < 1/2 (theta = 0): plan 0
    assert decision_uniform(3, 1) < 0.5 and c1 == 0


def test_cycle_mode_steps_every_cycle_by_hand() -> None:
    # gamma = .5. Cycle 0: decide (c0), reward 0:  z1 = s0,        Delta1 = 0
    # Cycle 1: reward 2 (no decision):              z2 = .5 s0,     Delta2 = (2 z2)/2 = .5 s0
    # Cycle 2: two decisions (c1, c2), reward 1:    z3 = .25 s0 + s1 + s2,
    #                                               Delta3 = Delta2 + (z3 - Delta2)/3
    learner = PSPLearner(LearnerConfig(gamma=0.5, update_every=1000, time_index="cycle",
                                       trace_decay="step", baseline_steps=0), 9)
    s0 = _score(learner.decide(TWO_PLANS))
    learner.reward(0.0)
    learner.reward(2.0)
    np.testing.assert_array_equal(learner.estimator.delta, 0.5 * s0)
    s1 = _score(learner.decide(TWO_PLANS))
    s2 = _score(learner.decide(TWO_PLANS))
    learner.reward(1.0)
    z3 = 0.25 * s0 + s1 + s2
    np.testing.assert_array_equal(learner.estimator.z, z3)
    np.testing.assert_allclose(learner.estimator.delta, 0.5 * s0 + (z3 - 0.5 * s0) / 3, rtol=1e-15)
    assert (learner.estimator.steps, learner.decisions) == (3, 3)


def test_cycle_mode_with_decision_decay_holds_the_trace_through_a_plan() -> None:
    # gamma = .5, trace_decay "decision", baseline over 1000 steps (its exact mean).
    # Cycle 0: decide (c0), reward 0:  z1 = .5*0 + s0 = s0;  b before = 0, r - b = 0
    # Cycles 1, 2 (no decision), rewards 0, 3: z stays s0; b before = 0, then 0:
    #   r - b = 0, then 3; b after cycle 2 = 3/3 = 1
    # Cycle 3: decide (c1), reward 0:  z4 = .5 s0 + s1; r - b = -1
    # Delta = (0 + 0 + 3 s0 - z4) / 4 = (2.5 s0 - s1) / 4
    config = LearnerConfig(gamma=0.5, update_every=1000, trace_decay="decision",
                           baseline_steps=1000)
    learner = PSPLearner(config, 9)
    s0 = _score(learner.decide(TWO_PLANS))
    for r in (0.0, 0.0, 3.0):
        learner.reward(r)
        np.testing.assert_array_equal(learner.estimator.z, s0)
    assert learner.estimator.baseline == 1.0
    s1 = _score(learner.decide(TWO_PLANS))
    learner.reward(0.0)
    np.testing.assert_array_equal(learner.estimator.z, 0.5 * s0 + s1)
    np.testing.assert_allclose(learner.estimator.delta, (2.5 * s0 - s1) / 4, rtol=1e-15)
    assert learner.estimator.baseline == 0.75
    # The trace still restarts at an episode boundary (a goal).
    learner.end_episode()
    np.testing.assert_array_equal(learner.estimator.z, [0.0, 0.0, 0.0])


def test_forced_choice_advances_the_stream_and_is_a_trace_step() -> None:
    # gamma = .5. Decision 0 (two plans, c0), R0 = 1; decision 1 forced, R1 = 1;
    # decision 2 closes the forced step:
    #   z1 = s(c0), Delta1 = s(c0); z2 = .5 s(c0) + 0, Delta2 = Delta1 + (z2 - Delta1)/2
    #   = .75 s(c0). Decision 2 draws u_2: forced decisions advance the index too.
    # Seed 3: u_1 = 0.016 would choose plan 0, u_2 = 0.771 chooses plan 1 (theta = 0:
    # each plan 1/2), so the choice tells which draw was used.
    learner = PSPLearner(DecisionConfig(gamma=0.5, update_every=1000), seed=3)
    s0 = _score(learner.decide(TWO_PLANS))
    learner.reward(1.0)
    assert learner.decide([[4.0, -1.0, 2.0]]) == 0
    learner.reward(1.0)
    assert decision_uniform(3, 1) < 0.5 < decision_uniform(3, 2)
    assert learner.decide(TWO_PLANS) == 1
    est = learner.estimator
    np.testing.assert_array_equal(est.z, 0.5 * s0)
    np.testing.assert_array_equal(est.delta, 0.75 * s0)
    assert (est.steps, learner.decisions) == (2, 3)


def test_invalid_decision_leaves_the_state_unchanged() -> None:
    learner = PSPLearner(DecisionConfig(), seed=1)
    learner.decide(TWO_PLANS)
    learner.reward(1.0)
    before = learner.state_digest()
    with pytest.raises(ValueError, match="not finite"):
        learner.decide([[0.0, float("nan"), 0.0]])
    with pytest.raises(ValueError, match="reward must be finite"):
        learner.reward(float("inf"))
    assert learner.state_digest() == before
    with pytest.raises(ValueError, match="seed"):
        PSPLearner(DecisionConfig(), seed=-1)


def _manual_run(config: LearnerConfig, seed: int, script: list) -> str:
    """The learner's documented semantics, composed by hand from policy + estimator."""
    policy = BoltzmannPolicy(config.n_features, config.temperature)
    est = GPOMDP(config)
    pending, accrued = None, 0.0
    for k, (features, rewards) in enumerate(script):
        if pending is not None:
            est.step(pending, accrued)
        choice = policy.sample(est.theta, features, decision_uniform(seed, k))
        pending, accrued = policy.score(est.theta, features, choice).tolist(), 0.0
        for r in rewards:
            accrued += r
    est.step(pending, accrued)  # end_episode: close the last step, then z = 0
    est.reset_trace()
    return est.state_digest()


def _script(n: int, seed: int) -> list:
    """n decisions: 1..6 active plans with random features, 0..3 rewards after each."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        features = rng.uniform(-1.0, 1.0, (int(rng.integers(1, 7)), 3))
        rewards = (rng.random(int(rng.integers(0, 4))) < 0.2).astype(float).tolist()
        out.append((features, rewards))
    return out


def test_learner_matches_manual_composition() -> None:
    config = DecisionConfig(update_every=7, step_size=2.0)
    script = _script(500, seed=4)
    learner = PSPLearner(config, seed=77)
    for features, rewards in script:
        learner.decide(features)
        for r in rewards:
            learner.reward(r)
    learner.end_episode()
    assert np.abs(learner.theta).max() > 0.1
    assert learner.estimator.state_digest() == _manual_run(config, 77, script)


def test_eleven_agents_stay_bit_identical() -> None:
    config = DecisionConfig(update_every=10, step_size=1.0)
    seed = 2008
    agents = [PSPLearner(config, seed) for _ in range(11)]
    stranger = PSPLearner(config, seed + 1)  # shows the digest notices a difference
    for features, rewards in _script(10_000, seed=5):
        choices = {agent.decide(features) for agent in agents}  # interleaved draws
        assert len(choices) == 1
        stranger.decide(features)
        for r in rewards:
            for agent in (*agents, stranger):
                agent.reward(r)
    assert agents[0].decisions == 10_000
    assert np.abs(agents[0].theta).max() > 0.1  # theta moved: the check is not vacuous
    assert len({agent.theta.tobytes() for agent in agents}) == 1
    assert len({agent.state_digest() for agent in agents}) == 1
    assert stranger.state_digest() != agents[0].state_digest()


def test_agreement_across_processes() -> None:
    # A fresh interpreter with another hash seed must reach the same state: nothing
    # depends on process-local state (hash randomisation, global RNG, ids).
    code = "from test_learning_agent import run_for_digest; print(run_for_digest())"
    env = {
        **os.environ,
        "PYTHONHASHSEED": "12345",
        "PYTHONPATH": os.pathsep.join([str(REPO), str(Path(__file__).parent)]),
    }
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    assert out.stdout.strip() == run_for_digest()


def run_for_digest() -> str:
    learner = PSPLearner(DecisionConfig(update_every=5), seed=99)
    for features, rewards in _script(2000, seed=6):
        learner.decide(features)
        for r in rewards:
            learner.reward(r)
    return learner.state_digest()


def _bandit(config: LearnerConfig, n: int, seed: int, delay: int = 0) -> float:
    """3 plans, reward 1 w.p. (.2, .3, .6) for plans (0, 1, 2); P(best) after n decisions.

    Features: plan i is e_i plus noise in [-.1, .1] (a new context every decision).
    With ``delay`` = 1 the reward earned by decision k arrives after decision k+1.
    """
    rng = np.random.default_rng(seed)
    p = np.array([0.2, 0.3, 0.6])
    noise = rng.uniform(-0.1, 0.1, (n, 3, 3))
    draws = rng.random(n)
    learner = PSPLearner(config, seed)
    owed: list[float] = []
    for i in range(n):
        choice = learner.decide(np.eye(3) + noise[i])
        owed.append(1.0 if draws[i] < p[choice] else 0.0)
        if len(owed) > delay:
            learner.reward(owed.pop(0))
    return float(learner.probabilities(np.eye(3))[2])


def test_contextual_bandit_learns_the_best_plan() -> None:
    # gamma = 0: a bandit has no delayed reward (with the default 0.95 the trace only
    # adds noise). Over 20 seeds P(best) after 10 000 decisions was >= 0.93.
    assert _bandit(DecisionConfig(gamma=0.0), 10_000, seed=1) > 0.8


def test_trace_credits_delayed_reward() -> None:
    # Each reward arrives one decision late, so it follows the *next* choice. Without a
    # trace (gamma = 0) it is credited to that, unrelated, choice and nothing is
    # learned; with gamma = .9 the trace still holds the causing choice's score.
    # Over 20 seeds: gamma .9 gave P(best) >= 0.91, gamma 0 a random walk <= 0.48 (with
    # the bandit's step size 0.5: its rewards come every decision, unlike soccer goals).
    assert _bandit(DecisionConfig(gamma=0.9, step_size=0.5), 20_000, seed=2, delay=1) > 0.8
    assert _bandit(DecisionConfig(gamma=0.0, step_size=0.5), 20_000, seed=2, delay=1) < 0.6
