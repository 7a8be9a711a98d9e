"""Boltzmann (softmax) policy over the active plans.

For active plans phi_0..phi_{n-1} with feature rows f_i = f(phi_i) in R^d and weights
theta:

    l_i   = (theta / T) · f_i                                (logits, temperature T)
    mu_i  = exp(l_i - m) / sum_j exp(l_j - m),  m = max_j l_j
    grad_theta log mu_c = (f_c - sum_i mu_i f_i) / T         (the score of choice c)

Subtracting m changes nothing mathematically and keeps exp() in [0, 1] (no overflow).
The choice for a uniform u in [0, 1) is the inverse CDF: the first c with
u < mu_0 + ... + mu_c.

The arithmetic is plain Python floats in a fixed order rather than numpy: for the few
(n ~ 5) active plans of a decision it is several times faster, and the result does not
depend on which BLAS kernel or SIMD exp numpy dispatches to on a given CPU. The only
platform dependence left is libm's exp(), so agents on hosts with the same OS image
compute the same bits; ``state_digest`` comparisons detect it if they ever do not.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from itertools import accumulate
from operator import mul

import numpy as np
from numpy.typing import ArrayLike, NDArray

Rows = list[list[float]]


class BoltzmannPolicy:
    """mu(phi) ∝ exp(theta · f(phi) / T) over the active plans of one decision."""

    def __init__(self, n_features: int = 3, temperature: float = 1.0) -> None:
        if n_features < 1:
            raise ValueError(f"n_features must be >= 1, got {n_features}")
        if not (math.isfinite(temperature) and temperature > 0.0):
            raise ValueError(f"temperature must be a finite number > 0, got {temperature}")
        self.n_features = n_features
        self.temperature = float(temperature)

    def validate_features(self, features: ArrayLike) -> Rows:
        """Check ``features`` is a finite (n >= 1, n_features) array; return it as rows."""
        try:
            arr = np.asarray(features, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"features must be a numeric (n, {self.n_features}) array: {exc}"
            ) from None
        if arr.ndim != 2 or arr.shape[1] != self.n_features:
            raise ValueError(
                f"features must have shape (n, {self.n_features}), one row per active "
                f"plan, got shape {arr.shape}"
            )
        if arr.shape[0] == 0:
            raise ValueError("features is empty: a decision needs at least one active plan")
        rows: Rows = arr.tolist()
        # One sum is finite iff every term is (inf + -inf is nan), short of overflowing
        # near 1e308, which is no sane feature either; locate the culprit only on error.
        if not math.isfinite(sum(map(sum, rows))):
            bad = next((i for i, row in enumerate(rows) if not all(map(math.isfinite, row))), None)
            what = "are too large" if bad is None else f"of active plan {bad} are not finite"
            raise ValueError(f"features {what}: {rows}")
        return rows

    def _theta(self, theta: ArrayLike) -> list[float]:
        values = np.asarray(theta, dtype=np.float64)
        if values.shape != (self.n_features,):
            raise ValueError(f"theta must have shape ({self.n_features},), got {values.shape}")
        out: list[float] = values.tolist()
        if not all(map(math.isfinite, out)):
            raise ValueError(f"theta is not finite: {out}")
        return out

    def _weights(self, theta: Sequence[float], rows: Rows) -> list[float]:
        """Unnormalised weights w_i = exp(l_i - max l), in [0, 1], the largest 1."""
        scaled = [w / self.temperature for w in theta]
        logits = [sum(map(mul, scaled, row)) for row in rows]
        # Finite inputs give non-finite logits only by overflow (then their sum is not finite).
        if not math.isfinite(sum(logits)):
            raise ValueError("theta · f overflows: features or theta are far too large")
        top = max(logits)
        return [math.exp(lg - top) for lg in logits]

    def _score(self, rows: Rows, weights: list[float], total: float, choice: int) -> list[float]:
        temp = self.temperature
        chosen = rows[choice]
        return [
            (chosen[k] - sum(map(mul, weights, column)) / total) / temp
            for k, column in enumerate(zip(*rows, strict=True))
        ]

    def choose(self, theta: Sequence[float], rows: Rows, u: float) -> tuple[int, list[float]]:
        """Inverse-CDF choice for ``u`` and its score; ``rows`` from validate_features.

        With unnormalised weights w, prefix sums P_c = w_0 + ... + w_c and W = P_{n-1},
        the choice is the first c with u * W < P_c. In round-to-nearest, u <= 1 - 2^-53
        and W >= 1 give fl(u * W) < W, so some c qualifies, and P_c > P_{c-1} means
        w_c > 0: a plan whose weight underflowed to 0 is never chosen.
        """
        weights = self._weights(theta, rows)
        prefix = list(accumulate(weights))
        total = prefix[-1]
        choice = bisect_right(prefix, u * total)
        return choice, self._score(rows, weights, total, choice)

    def probabilities(self, theta: ArrayLike, features: ArrayLike) -> NDArray[np.float64]:
        """mu_i for every active plan, shape (n,)."""
        weights = self._weights(self._theta(theta), self.validate_features(features))
        total = sum(weights)
        return np.array([w / total for w in weights])

    def score(self, theta: ArrayLike, features: ArrayLike, choice: int) -> NDArray[np.float64]:
        """grad_theta log mu_choice = (f_choice - E_mu[f]) / T, shape (n_features,)."""
        rows = self.validate_features(features)
        if isinstance(choice, bool) or not isinstance(choice, int | np.integer):
            raise ValueError(f"choice must be an integer index, got {choice!r}")
        if not 0 <= choice < len(rows):
            raise ValueError(f"choice {choice} is not an index of the {len(rows)} active plans")
        weights = self._weights(self._theta(theta), rows)
        return np.array(self._score(rows, weights, sum(weights), int(choice)))

    def sample(self, theta: ArrayLike, features: ArrayLike, u: float) -> int:
        """The plan index chosen by uniform ``u`` in [0, 1): a pure function of its inputs."""
        if not 0.0 <= u < 1.0:
            raise ValueError(f"u must be in [0, 1), got {u}")
        return self.choose(self._theta(theta), self.validate_features(features), u)[0]
