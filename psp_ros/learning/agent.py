"""PSPLearner: one agent's plan chooser = Boltzmann policy + GPOMDP + a seeded stream.

The 11 agents of a team each run their own PSPLearner and never exchange messages.
They stay bit-identical because every input is shared: the seed, the features of the
active plans at each decision, and the global reward stream. The random draw of
decision k is u_k = U(seed, k), a pure function (keyed BLAKE2b of k), never a shared
generator or numpy's global RNG, so it does not matter in which order, process or host
the agents draw.
"""

from __future__ import annotations

import hashlib
import math
import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from psp_ros.config import require
from psp_ros.learning.config import LearnerConfig
from psp_ros.learning.gpomdp import GPOMDP, EstimatorState, digest
from psp_ros.learning.policy import BoltzmannPolicy

_U64 = 1 << 64
_TO_UNIT = 2.0**-53
_PERSON = b"psp-decision"


def decision_uniform(seed: int, decision: int) -> float:
    """u = U(seed, decision) in [0, 1): uniform on the grid {j 2^-53}.

    The top 53 bits of BLAKE2b-64(key = seed, message = decision), both as 8-byte
    little-endian integers. A keyed hash is a counter-based generator: each (seed, k)
    gets an independent-looking draw in under a microsecond, whereas building a
    numpy Generator from SeedSequence([seed, k]) per draw costs ~10 us.
    """
    h = hashlib.blake2b(
        decision.to_bytes(8, "little"),
        digest_size=8,
        key=seed.to_bytes(8, "little"),
        person=_PERSON,
    )
    return (int.from_bytes(h.digest(), "little") >> 11) * _TO_UNIT


@dataclass(frozen=True)
class LearnerState:
    """Everything a PSPLearner needs to continue bit-exactly (see PSPLearner)."""

    # Seed shared by the team; with the decision index it fixes every draw.
    seed: int
    # Decision index k: decide() calls so far, forced choices included.
    decisions: int
    # The GPOMDP estimator: theta, z, Delta, t, steps.
    estimator: EstimatorState
    # Score not yet folded into the estimator: "decision" mode, the last decision's
    # (its reward is still accruing); "cycle" mode, the summed scores of decisions in
    # the current cycle. None when there is none.
    pending_score: tuple[float, ...] | None
    # "decision" mode: reward accrued since the last decision (0 in "cycle" mode).
    pending_reward: float

    def __post_init__(self) -> None:
        require(0 <= self.seed < _U64, f"seed must be in [0, 2**64), got {self.seed}")
        require(
            0 <= self.decisions < _U64, f"decisions must be in [0, 2**64), got {self.decisions}"
        )
        d = len(self.estimator.theta)
        require(
            self.pending_score is None or len(self.pending_score) == d,
            f"pending_score must be null or have {d} values",
        )
        require(
            all(map(math.isfinite, (*(self.pending_score or ()), self.pending_reward))),
            "pending_score and pending_reward must be finite",
        )

    def digest(self) -> str:
        """sha256 of the exact bytes of the whole state (the agreement check)."""
        d = len(self.estimator.theta)
        pending = self.pending_score
        extra = struct.pack(
            f"<2Q?{d}dd",
            self.seed,
            self.decisions,
            pending is not None,
            *(pending or (0.0,) * d),
            self.pending_reward,
        )
        return digest(self.estimator.pack(), extra)


class PSPLearner:
    """Chooses among active plans and learns theta from the global reward.

    Call order, identical on every agent:

    ``time_index="decision"``::

        decide(f_0) reward(r) reward(r) ... decide(f_1) reward(r) ... [end_episode()]

      ``decide`` first closes the previous decision's step with the reward summed
      since it (R(U_t)), which may update theta, then chooses with the current theta.
      Rewards before the first decision, or after ``end_episode`` and before the next
      decision, follow no choice and are dropped. The reward of the last decision is
      folded in by the next ``decide`` or by ``end_episode``.

    ``time_index="cycle"`` (the default, config/learning.yaml): exactly one
      ``reward(r)`` per simulation cycle, r being the reward of the transition that
      follows the ``decide`` calls made since the previous ``reward`` (0 if none).
      ``PlanningTeam.observe`` calls, at cycle t, ``reward`` with the reward the
      referee issued for the step into t (which followed cycle t-1's choices), then
      ``decide`` if the planner chooses at t. Each ``reward`` is one step; two
      decisions before one reward add their scores (the log-probability of the joint
      choice is the sum). With
      ``trace_decay="decision"`` a cycle without a decision leaves z as it is, so a
      choice keeps its full weight in z while its plan runs.

    A forced choice (exactly one active plan) returns 0 and its score is exactly 0, but
    it is still a decision: the decision index advances (so all agents keep using the
    same u_k) and, in "decision" mode, it is a step of the estimator: z decays by
    gamma and the forced plan's reward is credited to the earlier choices still in the
    trace. So t counts every decision point the planner reached, chosen or forced.
    """

    def __init__(self, config: LearnerConfig, seed: int) -> None:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < _U64:
            raise ValueError(f"seed must be an integer in [0, 2**64), got {seed!r}")
        self.config = config
        self._seed = seed
        self._policy = BoltzmannPolicy(config.n_features, config.temperature)
        self._estimator = GPOMDP(config)
        self._per_decision = config.time_index == "decision"
        self._decay_always = config.trace_decay == "step"
        self._decisions = 0
        self._pending: list[float] | None = None
        self._pending_reward = 0.0

    @classmethod
    def restore(cls, config: LearnerConfig, state: LearnerState) -> PSPLearner:
        """A learner that continues exactly from ``state`` (e.g. a checkpoint)."""
        learner = cls(config, state.seed)
        learner._estimator = GPOMDP(config, state.estimator)
        learner._decisions = state.decisions
        learner._pending = None if state.pending_score is None else list(state.pending_score)
        learner._pending_reward = state.pending_reward
        return learner

    def decide(self, features: ArrayLike) -> int:
        """Index of the chosen plan among the rows of ``features`` (n active plans, d)."""
        rows = self._policy.validate_features(features)
        if self._per_decision and self._pending is not None:
            self._estimator.step(self._pending, self._pending_reward)
        u = decision_uniform(self._seed, self._decisions)
        choice, score = self._policy.choose(self._estimator.theta_list, rows, u)
        self._decisions += 1
        if self._per_decision or self._pending is None:
            self._pending = score
            self._pending_reward = 0.0
        else:
            self._pending = [a + b for a, b in zip(self._pending, score, strict=True)]
        return choice

    def reward(self, r: float) -> None:
        """Global reward: accrues to the open decision, or is one cycle's step."""
        r = float(r)
        if not math.isfinite(r):
            raise ValueError(f"reward must be finite, got {r}")
        if self._per_decision:
            if self._pending is not None:
                self._pending_reward += r
            return
        pending = self._pending
        if pending is None:
            self._estimator.step_without_choice(r, self._decay_always)
        else:
            self._estimator.step(pending, r)
            self._pending = None

    def end_episode(self) -> None:
        """Close the open decision step with its reward, then z = 0 (theta, Delta kept).

        Call between independent episodes (end of a match; after a goal, before the
        kick-off) so that later rewards do not credit choices that cannot have caused
        them. In "cycle" mode call it after the cycle's ``reward``; a decision made in
        the cycle without a reward yet is dropped with the trace.
        """
        if self._per_decision and self._pending is not None:
            self._estimator.step(self._pending, self._pending_reward)
        self._pending = None
        self._pending_reward = 0.0
        self._estimator.reset_trace()

    def probabilities(self, features: ArrayLike) -> NDArray[np.float64]:
        """mu under the current theta, for logging; does not draw or change state."""
        return self._policy.probabilities(self._estimator.theta_list, features)

    @property
    def estimator(self) -> GPOMDP:
        """The GPOMDP estimator (theta, z, delta, t, steps as arrays and ints)."""
        return self._estimator

    @property
    def theta(self) -> NDArray[np.float64]:
        return self._estimator.theta

    @property
    def seed(self) -> int:
        return self._seed

    @property
    def decisions(self) -> int:
        return self._decisions

    def snapshot(self) -> LearnerState:
        pending = None if self._pending is None else tuple(self._pending)
        return LearnerState(
            seed=self._seed,
            decisions=self._decisions,
            estimator=self._estimator.snapshot(),
            pending_score=pending,
            pending_reward=self._pending_reward,
        )

    def state_digest(self) -> str:
        """sha256 hex of the exact state; equal on all agents while they agree."""
        return self.snapshot().digest()
