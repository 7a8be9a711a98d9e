"""Hyperparameters of the PSP learner (Boltzmann plan policy + GPOMDP, paper eq. (5)).

``config/learning.yaml`` holds the defaults; every agent of a team must load the same
values (and the same seed), or their choices and theta drift apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from psp_ros.config import config_dir, from_mapping, load_yaml, require

TIME_INDICES = ("decision", "cycle")
TRACE_DECAYS = ("step", "decision")


@dataclass(frozen=True)
class LearnerConfig:
    """One agent's learner. The time unit ``t`` of eq. (5) is set by ``time_index``.

    ``time_index="decision"``: ``t`` counts decision points (every ``decide()`` call,
    forced choices included) and ``R(U_t)`` is the reward accumulated from decision
    ``t`` up to decision ``t+1``. ``time_index="cycle"``: ``t`` counts simulation
    cycles, ``R(U_t)`` is the reward of cycle ``t``, and a cycle without a decision
    is a step with score zero, which decays the trace unless ``trace_decay`` is
    "decision". ``update_every`` and ``baseline_steps`` are in units of ``t``; ``gamma``
    discounts per step, or per decision with ``trace_decay="decision"``.
    """

    # Discount gamma of the eligibility trace z_{t+1} = gamma z_t + score_t, in [0, 1);
    # the paper uses 0.95. Credit reaches about 1/(1-gamma) = 20 steps back.
    gamma: float = 0.95
    # alpha in theta <- theta + alpha Delta, > 0. With t in cycles Delta is a mean over
    # K cycles in which a goal comes every 200-700 cycles: each goal moves theta by
    # about (alpha / K) z. Keep alpha / K when changing K (config/learning.yaml).
    step_size: float = 10000.0
    # K: estimator steps (units of t) between two theta updates; 0 and 1 both mean
    # "update after every step" (online).
    update_every: int = 3000
    # What t counts: "cycle" (simulation cycles) or "decision" (decision points).
    time_index: str = "cycle"
    # When z is discounted by gamma: "step" (every step of t) or "decision" (only at
    # steps where a plan was chosen, forced choices included; with time_index "cycle"
    # the trace then holds through a plan's run instead of fading within ~2 s).
    trace_decay: str = "decision"
    # Reward baseline: subtract b, the running mean of R(U_t), from R(U_t). 0 = none;
    # N > 0 = b is the exact mean of the first N rewards, then an exponential average
    # with rate 1/N. With time_index "cycle" and trace_decay "decision" this is the
    # average-reward correction R - rho tau of a semi-Markov decision process: a plan
    # is credited with the goals that follow it minus the goal rate times its run.
    baseline_steps: int = 20000
    # Boltzmann temperature T: mu(phi) ∝ exp(theta·f(phi) / T), > 0.
    temperature: float = 1.0
    # Initial theta, one weight per feature; zeros = uniform choice among active
    # plans (the paper's "planning without learning" baseline).
    theta_init: tuple[float, ...] = (0.0, 0.0, 0.0)
    # Length of f(phi): left sideline, right sideline, opponent goal in the paper.
    n_features: int = 3
    # Cap on |theta| (Euclidean), applied after each update by rescaling theta onto
    # the ball; None = no cap (the paper has none). It keeps every active plan
    # selectable: a softmax policy that has become nearly deterministic almost never
    # tries the plans it ranks low, so its gradient vanishes and it cannot adapt when
    # the opponent changes (config/learning.yaml has the measurement behind 10).
    max_theta_norm: float | None = 10.0
    # After each theta update, restart Delta's running average (Delta = 0, t = 0) so
    # each update uses only the last K steps' gradient estimate (GPOMDP batches,
    # OLPOMDP when K = 1). false keeps averaging from the start: with 1/(t+1) weights
    # Delta then freezes on gradients of long-gone thetas and theta drifts along it.
    # The trace z is never reset by an update.
    reset_delta_after_update: bool = True

    def __post_init__(self) -> None:
        # Accept any sequence (list from code, numpy array) but store an immutable tuple.
        object.__setattr__(self, "theta_init", tuple(float(w) for w in self.theta_init))
        require(0.0 <= self.gamma < 1.0, f"gamma must be in [0, 1), got {self.gamma}")
        require(self.step_size > 0.0, f"step_size must be > 0, got {self.step_size}")
        require(self.update_every >= 0, f"update_every must be >= 0, got {self.update_every}")
        require(
            self.time_index in TIME_INDICES,
            f"time_index must be one of {', '.join(TIME_INDICES)}, got {self.time_index!r}",
        )
        require(
            self.trace_decay in TRACE_DECAYS,
            f"trace_decay must be one of {', '.join(TRACE_DECAYS)}, got {self.trace_decay!r}",
        )
        require(self.baseline_steps >= 0, f"baseline_steps must be >= 0, got {self.baseline_steps}")
        require(self.temperature > 0.0, f"temperature must be > 0, got {self.temperature}")
        require(self.n_features >= 1, f"n_features must be >= 1, got {self.n_features}")
        require(
            len(self.theta_init) == self.n_features,
            f"theta_init must have n_features={self.n_features} values, got {len(self.theta_init)}",
        )
        require(
            all(math.isfinite(w) for w in self.theta_init),
            f"theta_init must be finite, got {self.theta_init}",
        )
        require(
            self.max_theta_norm is None or self.max_theta_norm > 0.0,
            f"max_theta_norm must be > 0 or null, got {self.max_theta_norm}",
        )

    @property
    def steps_per_update(self) -> int:
        """K with the "0 means online" convention resolved: always >= 1."""
        return max(1, self.update_every)

    def held_at(self, theta: Sequence[float], steps: int) -> LearnerConfig:
        """These settings with theta starting at ``theta`` and never updated in a run of
        ``steps`` steps (the first update would come after it): one fixed policy, as
        ``psp-ros match --theta`` plays it. Any finite theta, of any norm:
        ``max_theta_norm`` caps learned updates only."""
        return replace(self, theta_init=tuple(theta), update_every=steps + 1)


def theta_updates(config: LearnerConfig, cycles: int, steps_before: int = 0) -> int | None:
    """How many times a learner with ``config`` updates theta in a match of ``cycles``
    cycles, having taken ``steps_before`` steps already (a legacy policy's: its
    estimator counts on from them, ``reset_trace`` or not); None when its steps are
    decisions (time_index "decision"), which a count of cycles does not tell.

    With time_index "cycle" the learner takes one step a cycle (``PSPLearner.reward``)
    and updates theta when its step count reaches a multiple of update_every (K): the
    multiples of K in (steps_before, steps_before + cycles]."""
    if config.time_index != "cycle":
        return None
    k = config.steps_per_update
    return (steps_before + cycles) // k - steps_before // k


def theta_stays_note(config: LearnerConfig, cycles: int, steps_before: int = 0,
                     what: str = "a match") -> str | None:
    """One line when a learner with ``config`` cannot update theta in ``what`` of
    ``cycles`` cycles (``theta_updates`` is 0), counting its steps as it does; None when
    theta moves or when that cannot be told from cycles."""
    if theta_updates(config, cycles, steps_before) != 0:
        return None
    k = config.steps_per_update
    first = (steps_before // k + 1) * k
    before = f" after the legacy policy's {steps_before:,}" if steps_before else ""
    return (f"{what} of {cycles:,} cycles is {cycles:,} learner steps{before}, and theta is "
            f"updated every {k:,} (update_every): the first update would come at step "
            f"{first:,}, so theta will not move and psp plays as planning without learning")


def load_learner_config(source: str | Path | Mapping[str, Any],
                        where: str = "learning config") -> LearnerConfig:
    """LearnerConfig from a YAML file path or an already-loaded mapping (whose mistakes
    messages name ``where``)."""
    if isinstance(source, Mapping):
        return from_mapping(LearnerConfig, source, where)
    return from_mapping(LearnerConfig, load_yaml(source), str(source))


def default_learning(overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """config/learning.yaml as a mapping, with ``overrides`` (an experiment spec's or a
    launch file's ``learning:`` mapping) in place of its keys."""
    return {**load_yaml(config_dir() / "learning.yaml"), **(overrides or {})}
