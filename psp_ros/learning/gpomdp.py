"""GPOMDP gradient estimate of the paper's eq. (5), and the theta step that uses it.

One estimator step t consumes the score of the control chosen at t and the reward that
*followed* that choice (``R(U_t)``, reward accrued after the choice at t, before the
next step):

    z_{t+1}     = gamma z_t + grad mu_{U_t}(theta) / mu_{U_t}(theta)    (= the score)
    Delta_{t+1} = Delta_t + (R(U_t) z_{t+1} - Delta_t) / (t + 1)

so the reward of step t is weighted by a trace that already contains step t's own
score (and the older scores, discounted). Delta_t is the running mean of
R(U_s) z_{s+1} over the steps s < t of the current averaging window.

Two options of LearnerConfig change this. A step may leave z undiscounted
(``step(..., decay=False)``: the learner does so on cycles without a decision when
``trace_decay`` is "decision"). With ``baseline_steps`` N > 0, R(U_t) is replaced by
R(U_t) - b_t, where b_t is the mean of the rewards before step t (exact for the first N,
then an exponential average with rate 1/N). b_t does not depend on the choice at t.
When z decays every step, E[z] = 0, so b leaves the estimate's expectation as it was
(up to b's O(1/N) dependence on earlier rewards). When z decays only at decisions it
does not: a choice's score stays in z for as long as its plan (and the next few) run,
so each choice is charged b per cycle of that time, and the estimate becomes the
average-reward, semi-Markov one, where a decision earns the reward that followed it
minus the reward rate times the time it took.

Every K steps (counted by ``steps``) theta <- theta + alpha Delta, optionally rescaled
onto |theta| <= max_theta_norm; with ``reset_delta_after_update`` the window restarts
(Delta = 0, t = 0), so with K = 1 each update is alpha R(U_t) z_{t+1} (OLPOMDP).
"""

from __future__ import annotations

import hashlib
import math
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from psp_ros.config import require
from psp_ros.learning.config import LearnerConfig


@dataclass(frozen=True)
class EstimatorState:
    """The exact state of a GPOMDP estimator, as Python floats (bit-exact, picklable)."""

    # Policy weights theta.
    theta: tuple[float, ...]
    # Eligibility trace z_t.
    z: tuple[float, ...]
    # Gradient estimate Delta_t (running mean over the current window).
    delta: tuple[float, ...]
    # Eq. (5)'s t: steps averaged into Delta since it last restarted.
    t: int
    # Steps taken in total (drives the every-K update schedule).
    steps: int
    # Reward baseline b: running mean of R(U_t) (0 when the config has no baseline).
    baseline: float = 0.0
    # Rewards averaged into b so far (b is their exact mean until baseline_steps).
    baseline_n: int = 0

    def __post_init__(self) -> None:
        d = len(self.theta)
        require(d >= 1, "theta must not be empty")
        require(
            len(self.z) == d and len(self.delta) == d,
            f"theta, z and delta must have the same length, got {d}, {len(self.z)}, "
            f"{len(self.delta)}",
        )
        require(
            all(map(math.isfinite, (*self.theta, *self.z, *self.delta))),
            "theta, z and delta must be finite",
        )
        require(
            0 <= self.t <= self.steps, f"need 0 <= t <= steps, got t={self.t}, steps={self.steps}"
        )
        require(math.isfinite(self.baseline), "baseline must be finite")
        require(self.baseline_n >= 0, f"baseline_n must be >= 0, got {self.baseline_n}")

    def pack(self) -> bytes:
        """Little-endian float64 bytes of theta, z, delta, then t and steps as uint64.

        The baseline (b, n) follows only when either is nonzero, so a state
        without one keeps the digest it had before baselines existed and checkpoints
        saved then still load.
        """
        d = len(self.theta)
        out = struct.pack(f"<{3 * d}d2Q", *self.theta, *self.z, *self.delta, self.t, self.steps)
        if self.baseline_n or self.baseline:
            out += struct.pack("<dQ", self.baseline, self.baseline_n)
        return out


def digest(*parts: bytes) -> str:
    """sha256 hex of the concatenated parts: equal digests <=> bit-identical states."""
    h = hashlib.sha256()
    for part in parts:
        h.update(part)
    return h.hexdigest()


class GPOMDP:
    """Eq. (5) estimator plus the every-K theta step; see the module docstring."""

    def __init__(self, config: LearnerConfig, state: EstimatorState | None = None) -> None:
        self.config = config
        d = config.n_features
        if state is None:
            zeros = (0.0,) * d
            state = EstimatorState(config.theta_init, zeros, zeros, 0, 0)
        require(
            len(state.theta) == d,
            f"estimator state has {len(state.theta)} weights but n_features is {d}",
        )
        self._gamma = config.gamma
        self._alpha = config.step_size
        self._k = config.steps_per_update
        self._theta = list(state.theta)
        self._z = list(state.z)
        self._delta = list(state.delta)
        self._t = state.t
        self._steps = state.steps
        self._baseline_steps = config.baseline_steps
        self._b = state.baseline
        self._b_n = state.baseline_n

    def step(self, score: Sequence[float], reward: float, decay: bool = True) -> bool:
        """Fold in step t (its choice's score, the reward that followed); True if theta moved.

        ``decay=False`` adds the score to z without discounting it first (the trace
        decays only at decisions, see LearnerConfig.trace_decay).
        """
        if len(score) != len(self._z):
            raise ValueError(f"score must have {len(self._z)} values, got {len(score)}")
        gamma = self._gamma if decay else 1.0
        return self._fold([gamma * zi + si for zi, si in zip(self._z, score, strict=True)],
                          reward)

    def step_without_choice(self, reward: float, decay: bool = True) -> bool:
        """``step`` with a score of zeros (a step in which nothing was chosen), bit for
        bit, without building the zeros: the learner takes one every cycle without a
        decision, in every player."""
        gamma = self._gamma if decay else 1.0
        # "+ 0.0" is the zero score: it turns a -0.0 into 0.0, as step() does.
        return self._fold([gamma * zi + 0.0 for zi in self._z], reward)

    def _fold(self, z: list[float], reward: float) -> bool:
        """The rest of a step, given the new trace ``z``."""
        if not math.isfinite(reward):
            raise ValueError(f"reward must be finite, got {reward}")
        n = self._t + 1
        r = reward
        if self._baseline_steps:
            # b is the mean of the rewards *before* this one, so it does not depend on
            # this step's choice (what that does to the expectation: module docstring).
            b = self._b
            r = reward - b
            self._b_n += 1
            self._b = b + (reward - b) / min(self._b_n, self._baseline_steps)
        self._delta = [di + (r * zi - di) / n for di, zi in zip(self._delta, z, strict=True)]
        self._z = z
        self._t = n
        self._steps += 1
        if self._steps % self._k:
            return False
        self._update_theta()
        return True

    def _update_theta(self) -> None:
        alpha = self._alpha
        theta = [w + alpha * g for w, g in zip(self._theta, self._delta, strict=True)]
        cap = self.config.max_theta_norm
        if cap is not None:
            norm = math.hypot(*theta)
            if norm > cap:
                theta = [w * (cap / norm) for w in theta]
        self._theta = theta
        if self.config.reset_delta_after_update:
            self._delta = [0.0] * len(theta)
            self._t = 0

    @property
    def baseline(self) -> float:
        return self._b

    def reset_trace(self) -> None:
        """z = 0: later rewards no longer credit earlier choices (episode boundary)."""
        self._z = [0.0] * len(self._z)

    @property
    def theta_list(self) -> list[float]:
        """theta without a copy, for the policy's hot path; do not mutate."""
        return self._theta

    @property
    def theta(self) -> NDArray[np.float64]:
        return np.array(self._theta)

    @property
    def z(self) -> NDArray[np.float64]:
        return np.array(self._z)

    @property
    def delta(self) -> NDArray[np.float64]:
        return np.array(self._delta)

    @property
    def t(self) -> int:
        return self._t

    @property
    def steps(self) -> int:
        return self._steps

    def snapshot(self) -> EstimatorState:
        return EstimatorState(
            tuple(self._theta), tuple(self._z), tuple(self._delta), self._t, self._steps,
            self._b, self._b_n,
        )

    def state_digest(self) -> str:
        """sha256 of the exact bytes of theta, z, Delta, t and steps."""
        return digest(self.snapshot().pack())
