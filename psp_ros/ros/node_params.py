"""The nodes' parameters, without ROS: one record per node, each field a parameter.

A node's parameters are the fields of a frozen record (``RefereeParams``,
``PlayerParams``, ``OpponentParams``): its name, type and default are the field's, and
its description, range (inclusive) and choices are the field's metadata (``info``).
``Record.specs()`` lists them as ``ParamSpec`` values. The nodes declare those with
rclpy (``psp_ros.ros.params.declare_all`` builds the descriptors); the launcher
(``psp_ros.launch``) takes its defaults and the ranges it checks a match config
against from the same records, and writes each node's params file from one. So a
range or a default is written once, here. This module imports no rclpy.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from psp_ros.sim.state import CYCLE_SECONDS, MAX_CYCLES, UNUMS

SEED_MAX = 2**32 - 1
UNUM_RANGE = (UNUMS[0], UNUMS[-1])
LOCKSTEP, REALTIME = "lockstep", "realtime"
_INFO = "psp_ros.param"  # the metadata key of a parameter's description and limits


class NodeConfigError(ValueError):
    """A parameter value a node refuses; the message names the parameter and the fix."""


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One parameter: name, default (its type is the parameter's type) and constraints."""

    name: str
    default: Any
    description: str
    range: tuple[float, float] | None = None  # inclusive; int or float by default's type
    choices: Sequence[str] | Callable[[], Sequence[str]] | None = None
    check: Callable[[Any], str | None] | None = None  # returns an error message or None

    def choice_list(self) -> list[str]:
        """The allowed values of a string parameter ([]: any)."""
        if self.choices is None:
            return []
        return list(self.choices() if callable(self.choices) else self.choices)

    def contains(self, value: Any) -> bool:
        """Whether ``value`` is inside the range (True for a parameter without one)."""
        return self.range is None or self.range[0] <= value <= self.range[1]

    def limits_text(self) -> str:
        """The range as the launcher's errors say it: ``0..3000`` (whole numbers) or
        ``[0.001, 600]`` (decimals)."""
        if self.range is None:
            return "any value"
        lo, hi = self.range
        if isinstance(self.default, int):
            return f"{int(lo)}..{int(hi)}"
        return f"[{lo:g}, {hi:g}]"

    def validate(self, value: Any) -> None:
        """NodeConfigError unless ``value`` is one of the choices and passes the check
        (the range is rclpy's to check, through the descriptor)."""
        choices = self.choice_list()
        if choices and value not in choices:
            raise NodeConfigError(
                f"parameter {self.name}: {value!r} is not one of {', '.join(choices)}")
        if self.check is not None:
            problem = self.check(value)
            if problem:
                raise NodeConfigError(f"parameter {self.name}: {problem}")


def info(description: str, *, range: tuple[float, float] | None = None,
         choices: Sequence[str] | Callable[[], Sequence[str]] | None = None,
         check: Callable[[Any], str | None] | None = None) -> Mapping[str, Any]:
    """The metadata of a parameter's field: ``field(default=..., metadata=info(...))``."""
    return {_INFO: (description, range, choices, check)}


class NodeParams:
    """Base of a node's parameter record (a frozen dataclass whose fields carry ``info``)."""

    __slots__ = ()

    @classmethod
    def specs(cls) -> tuple[ParamSpec, ...]:
        """The node's parameters, in declaration order."""
        out = []
        for f in dataclasses.fields(cls):
            description, limits, choices, check = f.metadata[_INFO]
            default = f.default_factory() if f.default is dataclasses.MISSING \
                else f.default
            out.append(ParamSpec(f.name, default, description, limits, choices, check))
        return tuple(out)

    @classmethod
    def spec(cls, name: str) -> ParamSpec:
        """The parameter ``name``; KeyError if the node has none of that name."""
        for spec in cls.specs():
            if spec.name == name:
                return spec
        raise KeyError(f"{cls.__name__} has no parameter {name!r}")

    def as_params(self, omit: Sequence[str] = ()) -> dict[str, Any]:
        """The values as a params file's ``ros__parameters`` (lists as lists), but ``omit``."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name not in omit:
                value = getattr(self, f.name)
                out[f.name] = list(value) if isinstance(value, list | tuple) else value
        return out


def params_help(specs: Sequence[ParamSpec], example: str) -> str:
    """The parameters of a node for its ``--help``: name, default, range or choices."""
    lines = [f"ROS parameters (--ros-args -p NAME:=VALUE, or --params-file FILE as in "
             f"{example}):"]
    for spec in specs:
        default = spec.default
        shown = ("true" if default else "false") if isinstance(default, bool) \
            else repr(default) if isinstance(default, str) else str(default)
        limits = f", {spec.range[0]}..{spec.range[1]}" if spec.range is not None else ""
        if spec.choices is not None:
            limits += ", one of " + " ".join(spec.choice_list())
        lines.append(f"  {spec.name} ({shown}{limits}): {spec.description}")
    return "\n".join(lines)


def unums_check(value: Any) -> str | None:
    """Check for a list of distinct uniform numbers (1..11)."""
    lo, hi = UNUM_RANGE
    unums = list(value)
    if not unums:
        return f"needs at least one uniform number ({lo}..{hi})"
    if any(not isinstance(u, int) or not lo <= u <= hi for u in unums):
        return f"uniform numbers must be integers {lo}..{hi}, got {unums}"
    if len(set(unums)) != len(unums):
        return f"uniform numbers must be distinct, got {unums}"
    return None


def _markers_period_check(value: float) -> str | None:
    return None if value == 0 or value >= 0.01 else \
        "0 (no markers) or at least 0.01 s (a message costs about 0.8 ms to send)"


def _team_names() -> list[str]:
    from psp_ros.teams import team_names

    return team_names()


_SIM_CONFIG = info("simulator YAML file; empty for config/sim.yaml")
_EXIT_ON_TIME_OVER = info("end the node when the referee reports TIME_OVER")
_CHECKPOINT_DIR = info(
    "folder of this node's checkpoints (psp_ros.ros.checkpoints): saved every "
    "checkpoint_every cycles, and how the node comes back from a crash; empty: none")
_CHECKPOINT_EVERY = info(
    "cycles between checkpoints; the same for every node of a match (they save at the "
    "same cycles)", range=(1, MAX_CYCLES))
CHECKPOINT_EVERY = 500


@dataclass(frozen=True, slots=True)
class RefereeParams(NodeParams):
    """The referee node's parameters (psp_ros.ros.referee_node)."""

    seed: int = field(default=1, metadata=info(
        "match seed: spawns the physics, home and away streams", range=(0, SEED_MAX)))
    sim_config: str = field(default="", metadata=_SIM_CONFIG)
    mode: str = field(default=LOCKSTEP, metadata=info(
        "lockstep (step when all commands are in) or realtime", choices=(LOCKSTEP, REALTIME)))
    max_cycles: int = field(default=0, metadata=info(
        "end the match (TIME_OVER) after this many cycles; 0: never", range=(0, MAX_CYCLES)))
    lockstep_timeout: float = field(default=60.0, metadata=info(
        "seconds to wait for a node's command of a cycle before it gets a no-op (a miss, "
        "counted) and is not waited for again until it answers; long enough for a "
        "crashed node to be restarted and catch up", range=(0.001, 600.0)))
    startup_timeout: float = field(default=60.0, metadata=info(
        "seconds to wait before kick-off for every controlled node to answer once",
        range=(0.0, 3600.0)))
    cycle_period: float = field(default=CYCLE_SECONDS, metadata=info(
        "realtime mode: wall-clock seconds per cycle", range=(0.001, 10.0)))
    left_unums: list[int] = field(default_factory=lambda: list(UNUMS), metadata=info(
        "uniform numbers of the left team that have a player node (others: no-op)",
        check=unums_check))
    expect_opponent: bool = field(default=True, metadata=info(
        "whether an opponent node drives the right team"))
    opponent_node: str = field(default="opponent", metadata=info(
        "the node (its name in the match's namespace) whose commands drive the right team; "
        "empty: the first node that publishes them (an opponent of your own: away: "
        "external)"))
    diagnostics_period: float = field(default=1.0, metadata=info(
        "seconds between /diagnostics messages", range=(0.05, 3600.0)))
    wait_for_recorder: str = field(default="", metadata=info(
        "before kick-off, also wait (startup_timeout at most) until this bag recorder (the "
        "node name of a psp-ros bag record, or 'any') says it has cycle 0 from every node, "
        "so that it records the match from cycle 0; empty: do not wait"))
    markers_period: float = field(default=0.1, metadata=info(
        "wall-clock seconds between /psp/markers messages, sent only while subscribed; 0: "
        "no markers", range=(0.0, 3600.0), check=_markers_period_check))
    summary_path: str = field(default="", metadata=info(
        "also write the end-of-match summary JSON to this file"))
    linger: float = field(default=0.5, metadata=info(
        "seconds to stay up after TIME_OVER so the last state is delivered",
        range=(0.0, 60.0)))
    checkpoint_dir: str = field(default="", metadata=_CHECKPOINT_DIR)
    checkpoint_every: int = field(default=CHECKPOINT_EVERY, metadata=_CHECKPOINT_EVERY)
    resume: bool = field(default=False, metadata=info(
        "start from the latest checkpoint in checkpoint_dir (a restarted referee): the "
        "match goes on from that cycle, every node going back to its own checkpoint"))
    silent_after: float = field(default=5.0, metadata=info(
        "seconds a node may leave the open cycle unanswered before /diagnostics names it "
        "silent (the launcher restarts a silent node after restart_silent)",
        range=(0.1, 3600.0)))


@dataclass(frozen=True, slots=True)
class PlayerParams(NodeParams):
    """A player node's parameters (psp_ros.ros.player_node; players_node: all but unum)."""

    unum: int = field(default=1, metadata=info(
        "uniform number of this player (left team)", range=UNUM_RANGE))
    team: str = field(default="non-planning", metadata=info(
        "team brain this player runs its copy of", choices=_team_names))
    seed: int = field(default=1, metadata=info(
        "match seed (the home team's stream is derived from it)", range=(0, SEED_MAX)))
    sim_config: str = field(default="", metadata=_SIM_CONFIG)
    pool: str = field(default="", metadata=info(
        "plan pool (folder or .plan file) of a planning team; empty for "
        "config/planning.yaml's"))
    learning: str = field(default="", metadata=info(
        "learner YAML of a planning team; empty for config/learning.yaml"))
    policy_in: str = field(default="", metadata=info(
        "legacy policy YAML a psp team starts from; empty: a fresh policy (theta 0)"))
    reset_trace: bool = field(default=False, metadata=info(
        "with policy_in: keep theta, restart the trace, the gradient estimate and the "
        "reward baseline"))
    checkpoint_dir: str = field(default="", metadata=_CHECKPOINT_DIR)
    checkpoint_every: int = field(default=CHECKPOINT_EVERY, metadata=_CHECKPOINT_EVERY)
    final_status_dir: str = field(default="", metadata=info(
        "folder for final_status_player_N.json and, for a learning team, "
        "policy_player_N.yaml at TIME_OVER; empty: none"))
    exit_on_time_over: bool = field(default=True, metadata=_EXIT_ON_TIME_OVER)


@dataclass(frozen=True, slots=True)
class OpponentParams(NodeParams):
    """The opponent node's parameters (psp_ros.ros.opponent_node)."""

    team: str = field(default="opp_a", metadata=info(
        "team brain of the right team", choices=_team_names))
    seed: int = field(default=1, metadata=info(
        "match seed (the away team's stream is derived from it)", range=(0, SEED_MAX)))
    sim_config: str = field(default="", metadata=_SIM_CONFIG)
    checkpoint_dir: str = field(default="", metadata=_CHECKPOINT_DIR)
    checkpoint_every: int = field(default=CHECKPOINT_EVERY, metadata=_CHECKPOINT_EVERY)
    exit_on_time_over: bool = field(default=True, metadata=_EXIT_ON_TIME_OVER)
