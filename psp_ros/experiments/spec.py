"""Experiment specs (config/experiments/*.yaml): which methods, opponent, budget, seeds."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from psp_ros.config import ConfigError, config_dir, from_mapping, load_yaml, require

TEAMS = ("non-planning", "random-plans", "psp")


@dataclass(frozen=True, slots=True)
class PolicySource:
    """Start from the legacy policy another experiment's method saved (same seed)."""

    # The experiment whose results hold the policy (e.g. fig5).
    experiment: str
    # The method of that experiment (e.g. psp).
    method: str


@dataclass(frozen=True, slots=True)
class Method:
    """One compared line of a figure."""

    # Name in legends, CSV and file names (letters, digits, '-', '_').
    name: str
    # Team brain: non-planning, random-plans or psp.
    team: str
    # Plan pool for planning teams (relative to config/), e.g. plans/pool30.
    pool: str | None = None
    # Start from a saved policy (psp only).
    policy_from: PolicySource | None = None
    # With policy_from: keep theta but restart the trace z, the estimate Delta and the
    # reward baseline.
    reset_trace: bool = False

    def __post_init__(self) -> None:
        require(bool(self.name) and all(c.isalnum() or c in "-_" for c in self.name),
                f"method name {self.name!r}: use letters, digits, '-' and '_'")
        require(self.team in TEAMS,
                f"method {self.name}: team must be one of {', '.join(TEAMS)}, got {self.team!r}")
        if self.team == "non-planning":
            require(self.pool is None, f"method {self.name}: non-planning takes no pool")
        else:
            require(self.pool is not None, f"method {self.name}: {self.team} needs a pool")
        require(self.policy_from is None or self.team == "psp",
                f"method {self.name}: only psp starts from a saved policy")


@dataclass(frozen=True, slots=True)
class ExperimentSpec:
    """A figure of the paper as an experiment."""

    # Short name: results go to results/<name>/.
    name: str
    # Plot title.
    title: str
    # The opponent team (opp_a, opp_b, ...).
    opponent: str
    # The compared methods.
    methods: tuple[Method, ...]
    # Simulated hours per run (the paper: 20).
    hours: float = 20.0
    # Averaging window of the curve in simulated minutes (the paper: 15).
    window_minutes: float = 15.0
    # Seeds; every method runs once per seed.
    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    # Overrides of config/learning.yaml for the psp methods.
    learning: dict[str, Any] = field(default_factory=dict)
    # What the paper reports for this figure, for the results table (free text per method).
    paper: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require(self.hours > 0, "hours must be > 0")
        require(self.window_minutes > 0, "window_minutes must be > 0")
        require(self.window_minutes * 60 <= self.hours * 3600,
                "window_minutes must not exceed the run length")
        require(len(self.seeds) >= 1 and len(set(self.seeds)) == len(self.seeds),
                "seeds must be a non-empty list of distinct integers")
        names = [m.name for m in self.methods]
        require(len(names) >= 1 and len(set(names)) == len(names),
                "methods must have distinct names")

    @property
    def cycles(self) -> int:
        return round(self.hours * 36000)

    @property
    def window_cycles(self) -> int:
        return round(self.window_minutes * 600)

    def scaled(self, hours: float | None = None, seeds: int | None = None,
               window_minutes: float | None = None) -> ExperimentSpec:
        """The same spec with a shorter budget (smoke tests, quick looks)."""
        return replace(
            self,
            hours=self.hours if hours is None else hours,
            seeds=self.seeds if seeds is None else self.seeds[:seeds],
            window_minutes=self.window_minutes if window_minutes is None else window_minutes,
        )


def load_spec(path: str | Path) -> ExperimentSpec:
    """Read a spec; a bare name (fig5) means config/experiments/fig5.yaml."""
    p = Path(path)
    if not p.suffix and not p.exists():
        p = config_dir() / "experiments" / f"{p.name}.yaml"
    if not p.exists():
        known = sorted(f.stem for f in (config_dir() / "experiments").glob("*.yaml"))
        raise ConfigError(f"{path}: no such experiment spec; known specs: {', '.join(known)}")
    data = load_yaml(p)
    data.setdefault("name", p.stem)
    return from_mapping(ExperimentSpec, data, str(p))
