"""Experiment specs (config/experiments/*.yaml): which methods, opponent, budget, seeds."""

from __future__ import annotations

import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from psp_ros.config import ConfigError, config_dir, from_mapping, load_yaml, repeated, require
from psp_ros.learning import LearnerConfig, load_learner_config
from psp_ros.learning.config import default_learning

TEAMS = ("non-planning", "random-plans", "psp")
# psp-ros experiment --mode distributed: player nodes per process unless told (the
# report's reproduce column leaves the default out).
DEFAULT_PLAYERS_PER_PROCESS = 11

# Points of the curve of a run that is shorter than its window once it is fitted (the
# window becomes a quarter of the run): what ``psp-ros experiment --hours`` does, and what
# the refusal of a spec whose window is longer than its runs suggests.
SHORT_RUN_WINDOWS = 4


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
        require(not self.reset_trace or self.policy_from is not None,
                f"method {self.name}: reset_trace needs a policy_from (it restarts the "
                f"trace of the policy the method starts from)")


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
    # Averaging window of the curve in simulated minutes (the paper: 15); at most a run.
    window_minutes: float = 15.0
    # Seeds; every method runs once per seed.
    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    # Overrides of config/learning.yaml for the psp methods.
    learning: dict[str, Any] = field(default_factory=dict)
    # What the paper reports for this figure, for the results table (free text per method).
    paper: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require(self.hours > 0, f"hours must be > 0, got {self.hours:g}")
        require(self.window_minutes > 0,
                f"window_minutes must be > 0, got {self.window_minutes:g}")
        run_minutes = self.hours * 60
        require(self.window_minutes <= run_minutes,
                f"window_minutes {self.window_minutes:g} is longer than a run (hours "
                f"{self.hours:g} = {run_minutes:g} simulated min): set window_minutes to at "
                f"most {run_minutes:g} ({run_minutes / SHORT_RUN_WINDOWS:g} gives the curve "
                f"{SHORT_RUN_WINDOWS} points) or hours to at least "
                f"{self.window_minutes / 60:g}")
        seeds = list(self.seeds)
        require(len(seeds) >= 1, "seeds must list at least one seed, got []")
        twice = repeated(seeds)
        require(not twice, f"seeds must be distinct, got {seeds} "
                           f"({', '.join(map(str, twice))} more than once)")
        require(all(s >= 0 for s in seeds), f"seeds must be >= 0, got {seeds}")
        names = [m.name for m in self.methods]
        require(len(names) >= 1, "the spec needs at least one method under 'methods:', "
                                 "got none")
        twice = repeated(names)
        require(not twice, f"method names must be distinct, got {', '.join(twice)} "
                           f"more than once")
        if self.learning is None:  # "learning:" left empty: nothing overridden
            object.__setattr__(self, "learning", {})
        require(isinstance(self.learning, Mapping),
                f"learning: expected keys of config/learning.yaml to override (e.g. "
                f"learning: {{step_size: 5000.0}}), got {type(self.learning).__name__} "
                f"{self.learning!r}")
        default_learning()  # config/learning.yaml's own mistakes name that file
        try:  # checked now, whether or not a psp method reads it, not in a worker
            self.learner_config()
        except ConfigError as exc:
            text = str(exc)
            raise ConfigError(text if text.startswith("learning") else f"learning: {text}"
                              ) from None

    def learner_config(self) -> LearnerConfig:
        """The learner a psp method runs with: config/learning.yaml with the spec's
        ``learning`` overrides."""
        return load_learner_config(default_learning(self.learning), where="learning")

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


def spec_path(path: str | Path) -> Path:
    """The file of a spec: ``path`` itself, or for a bare name (fig5)
    config/experiments/fig5.yaml. A missing one is a ConfigError listing the known specs."""
    p = Path(path)
    if not p.suffix and not p.is_file():
        p = config_dir() / "experiments" / f"{p.name}.yaml"
    if not p.is_file():
        raise ConfigError(f"{path}: no such experiment spec; known specs: "
                          f"{', '.join(known_specs())}")
    return p


def known_specs() -> list[str]:
    """The names of the specs in config/experiments (fig4, fig5, ...)."""
    return sorted(f.stem for f in (config_dir() / "experiments").glob("*.yaml"))


def spec_argument(path: str | Path) -> str:
    """How a command line names the spec file ``path``: config/experiments/NAME.yaml for
    a spec of config/experiments, else the path from the working directory (absolute
    when it is not under it), quoted for a shell."""
    p = Path(path).resolve()
    bundled = (config_dir() / "experiments").resolve()
    if p.parent == bundled:
        return f"config/experiments/{p.name}"
    try:
        shown = p.relative_to(Path.cwd().resolve())
    except ValueError:
        shown = p
    return shlex.quote(str(shown))


def load_spec(path: str | Path) -> ExperimentSpec:
    """Read a spec; a bare name (fig5) means config/experiments/fig5.yaml. Every mistake
    in it is a ConfigError that starts with the spec's file."""
    p = spec_path(path)
    data = load_yaml(p)
    data.setdefault("name", p.stem)
    where = str(p)
    return from_mapping(ExperimentSpec, data, where)  # its errors name the file
