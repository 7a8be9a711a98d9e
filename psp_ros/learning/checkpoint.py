"""Save and load a learned ("legacy") policy with the full learner state, as YAML.

theta weights features, not plans, so a policy learned on one plan pool can drive
another (the paper's pool30 -> pool45 experiment) as long as the features are computed
the same way; the feature-definition string guards that. Floats are written by PyYAML
as ``repr`` (shortest round-trip form, with a '.' so YAML reads them back as floats),
which restores every float64 bit-exactly; a sha256 of the state is stored and checked.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import yaml

from psp_ros.config import ConfigError, from_mapping, load_yaml, require
from psp_ros.learning.agent import LearnerState, PSPLearner
from psp_ros.learning.config import LearnerConfig
from psp_ros.learning.gpomdp import EstimatorState

FORMAT = "psp_ros.learning.checkpoint/1"


@dataclass(frozen=True)
class PoolIdentity:
    """Which plan pool a policy was learned with."""

    # Pool name, e.g. "pool30".
    name: str
    # Caller-computed hash of the pool's content (e.g. sha256 of its plan files).
    content_hash: str

    def __post_init__(self) -> None:
        require(bool(self.name), "pool name must not be empty")
        require(bool(self.content_hash), "pool content_hash must not be empty")


@dataclass(frozen=True)
class CheckpointFile:
    """The YAML document, field for field."""

    # FORMAT: the layout version of this file.
    format: str
    # Identifier/version of how f(phi) is computed; theta is meaningless under another.
    feature_definition: str
    # The pool the policy was learned with.
    pool: PoolIdentity
    # The learner's hyperparameters.
    config: LearnerConfig
    # theta, z, Delta, counters, seed and the open step.
    state: LearnerState
    # LearnerState.digest() at save time.
    state_digest: str


@dataclass(frozen=True)
class Checkpoint:
    """A loaded checkpoint: the learner ready to continue, and where it came from."""

    learner: PSPLearner
    # The pool the checkpoint was saved with.
    pool: PoolIdentity
    feature_definition: str
    # True if loaded into another pool (name or content hash differ).
    transferred: bool


def save_checkpoint(
    path: str | Path, learner: PSPLearner, *, pool: PoolIdentity, feature_definition: str
) -> None:
    """Write ``learner``'s config and exact state.

    Atomic (a temporary file in the same folder, then rename), so a crash never leaves
    a half-written legacy policy and concurrent writers of identical agents are safe.
    """
    path = Path(path)
    state = learner.snapshot()
    record = CheckpointFile(FORMAT, feature_definition, pool, learner.config, state, state.digest())
    text = (
        "# PSP policy checkpoint (psp_ros.learning.checkpoint). Floats are exact;\n"
        "# editing state changes state_digest and the file is then refused.\n"
        + yaml.safe_dump(dataclasses.asdict(record), sort_keys=False)
    )
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o644)  # mkstemp's 0600 would hide the policy from other users
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_checkpoint(
    path: str | Path,
    *,
    pool: PoolIdentity,
    feature_definition: str,
    reset_estimator: bool = False,
    config: LearnerConfig | None = None,
    seed: int | None = None,
) -> Checkpoint:
    """Load a checkpoint for a run on ``pool`` whose features follow ``feature_definition``.

    Any pool is accepted (theta is per feature); a different feature definition is a
    ConfigError. ``reset_estimator`` keeps theta, the seed and the counters ``steps``
    and ``decisions`` but clears z, Delta, t, the reward baseline and the open step:
    use it when the new run's rewards should not be credited to the old run's choices,
    nor measured against the old run's goal rate (e.g. a new pool or opponent).
    ``config`` replaces the saved hyperparameters (its theta_init is ignored: theta
    comes from the file). ``seed`` replaces the saved seed of the plan-choice draws: a
    new run from a legacy policy draws its own, so runs from one policy with different
    seeds choose independently (None: the saved stream continues).
    """
    record, learner = _read(path, feature_definition, reset_estimator, config, seed)
    return Checkpoint(
        learner=learner,
        pool=record.pool,
        feature_definition=record.feature_definition,
        transferred=record.pool != pool,
    )


def saved_steps(path: str | Path) -> int:
    """The learner steps a saved policy has taken (its estimator's ``steps``): a run from
    it counts on from them, so they decide when it next updates theta. ConfigError for
    a file that is not a policy."""
    data = load_yaml(path)
    if data.get("format") != FORMAT:
        raise ConfigError(f"{path}: not a {FORMAT} file (format: {data.get('format')!r})")
    return from_mapping(CheckpointFile, data, str(path)).state.estimator.steps


def check_checkpoint(path: str | Path, *, feature_definition: str,
                     reset_estimator: bool = False, config: LearnerConfig | None = None
                     ) -> None:
    """The ConfigError ``load_checkpoint`` would raise, if any: for a runner to check its
    start policies before it plays anything."""
    _read(path, feature_definition, reset_estimator, config, None)


def _read(path: str | Path, feature_definition: str, reset_estimator: bool,
          config: LearnerConfig | None, seed: int | None
          ) -> tuple[CheckpointFile, PSPLearner]:
    where = str(path)
    data = load_yaml(path)
    if data.get("format") != FORMAT:
        raise ConfigError(f"{where}: not a {FORMAT} file (format: {data.get('format')!r})")
    record = from_mapping(CheckpointFile, data, where)
    if record.feature_definition != feature_definition:
        raise ConfigError(
            f"{where}: policy was learned with feature definition "
            f"{record.feature_definition!r}, but this run computes features as "
            f"{feature_definition!r}; its theta weights other quantities and cannot be reused"
        )
    if record.state.digest() != record.state_digest:
        raise ConfigError(f"{where}: state does not match state_digest (edited or "
                          f"corrupted); a saved policy continues a learner exactly, so it "
                          f"cannot be edited: to play fixed weights use psp-ros match "
                          f"--theta=W1,W2,W3, to start learning from chosen ones set "
                          f"theta_init in a learning YAML (--learning)")
    cfg = record.config if config is None else config
    state = record.state
    d = len(state.estimator.theta)
    if cfg.n_features != d:
        raise ConfigError(f"{where}: checkpoint has {d} weights but n_features is {cfg.n_features}")
    if cfg.time_index != record.config.time_index and not reset_estimator:
        raise ConfigError(
            f"{where}: its trace z, Delta and t were accumulated with time_index="
            f"{record.config.time_index!r}, and this run's is {cfg.time_index!r}: restart "
            f"them (--reset-trace for match and launch, reset_trace: true for an "
            f"experiment's method) or learn with time_index {record.config.time_index!r}"
        )
    if seed is not None:
        state = dataclasses.replace(state, seed=seed)
    if reset_estimator:
        zeros = (0.0,) * d
        estimator = EstimatorState(state.estimator.theta, zeros, zeros, 0, state.estimator.steps)
        state = dataclasses.replace(
            state, estimator=estimator, pending_score=None, pending_reward=0.0
        )
    return record, PSPLearner.restore(cfg, state)
