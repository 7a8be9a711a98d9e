"""The match file of ``psp-ros launch`` (config/match.yaml): schema, checks, run folder.

The defaults and ranges the match file shares with the nodes' parameters (seed, the
time-outs, the cycle period, the teams, the players) are read from the nodes' own
parameter records (psp_ros.ros.node_params), so a launch config is refused for the
same values the referee or a player node would refuse.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from psp_ros.config import ConfigError, from_mapping, load_yaml, require
from psp_ros.ros.node_params import (
    UNUM_RANGE,
    OpponentParams,
    ParamSpec,
    PlayerParams,
    RefereeParams,
)
from psp_ros.ros.topics import EXTERNAL, NAMESPACE, check_namespace
from psp_ros.ros.transport import DOMAIN_ID_MAX

_REFEREE, _PLAYER, _OPPONENT = RefereeParams(), PlayerParams(), OpponentParams()  # defaults
NODE_PARTS = ("referee", "players", "opponent")  # what ``nodes`` may list


@dataclass(frozen=True, slots=True)
class MatchLaunchConfig:
    """config/match.yaml: what the launcher starts. Times in wall-clock seconds."""

    # Match seed: every random stream (physics, home, away) is spawned from it.
    seed: int = _REFEREE.seed
    # The left (our) team's brain in every player node, and the opponent's.
    home: str = _PLAYER.team
    away: str = _OPPONENT.team
    # lockstep (step when every command is in; learning, tests) or realtime (100 ms).
    mode: str = _REFEREE.mode
    # Cycles until TIME_OVER (0: until stopped).
    max_cycles: int = 3000
    # Simulator YAML (null: config/sim.yaml); relative paths: from the working directory.
    sim_config: str | None = None
    # Lockstep: seconds to wait for a cycle's commands before no-ops (misses counted).
    lockstep_timeout: float = _REFEREE.lockstep_timeout
    # Seconds to wait before kick-off for every node to answer once.
    startup_timeout: float = _REFEREE.startup_timeout
    # Realtime mode: seconds per cycle.
    cycle_period: float = _REFEREE.cycle_period
    # Uniform numbers that get a player node (the others stand still, uncounted).
    players: tuple[int, ...] = tuple(_REFEREE.left_unums)
    # 1: one process per player; 11: all player nodes in one process.
    players_per_process: int = 1
    # Whether an opponent node runs (false: the right team stands still).
    opponent: bool = _REFEREE.expect_opponent
    # Planning home teams (psp, random-plans) only. Plan pool: a folder or .plan file
    # (null: config/planning.yaml's). Relative paths: from the working directory, else
    # from config/ (plans/pool45).
    pool: str | None = None
    # Learner settings: a learner YAML file, or a mapping of keys that override
    # config/learning.yaml (e.g. {update_every: 10}); null: config/learning.yaml.
    learning: str | dict[str, Any] | None = None
    # psp only: a legacy policy YAML every player starts from (null: theta 0), and
    # whether to restart its trace and gradient estimate (keeping theta). Each learning
    # player leaves its final policy in the run folder (policy_player_N.yaml).
    policy_in: str | None = None
    reset_trace: bool = _PLAYER.reset_trace
    # Goal-rate plot (RUN_DIR/goal_rate.png): simulated seconds per window; 0: no plot.
    plot_window: float = 30.0
    # ROS_DOMAIN_ID for every node (null: inherit the environment's).
    ros_domain_id: int | None = None
    # The ROS namespace of every node and topic of the match (/psp: /psp/world_state,
    # /psp/referee). Matches under different namespaces share a ROS domain without
    # hearing each other; one namespace holds one match.
    namespace: str = NAMESPACE
    # Stop sequence: seconds to wait after SIGINT, then after SIGTERM, before SIGKILL.
    sigint_timeout: float = 5.0
    sigterm_timeout: float = 3.0
    # How many times a player or opponent node that crashes (exits with a non-zero code
    # before the match is over) is started again; 0: never. A stateless brain rejoins
    # seamlessly in lockstep (the referee waits for it); a PSP player restarts its
    # learner from scratch, which the final agreement check reports.
    respawn: int = 2
    # Linux scheduling policy of the player and opponent processes: batch (SCHED_BATCH:
    # a node woken by the referee's world state does not preempt the referee while it
    # is still sending that state to the others; psp_ros.ros.scheduling)
    # or normal. The referee always runs under the normal policy.
    node_scheduling: str = "batch"
    # Record the match's topics to a bag (RUN_DIR/bag, MCAP; psp-ros bag info reads it),
    # from cycle 0: the referee waits for the recorder before kick-off.
    record: bool = False
    # The parts of the match this launcher starts (the others run elsewhere, e.g. on
    # another host with the same match file): referee, players, opponent.
    nodes: tuple[str, ...] = NODE_PARTS
    # Every node saves its state every this many cycles in RUN_DIR/checkpoints, so that
    # a crashed one (the referee too) is restarted where it was and the match goes on
    # exactly as without the crash; 0: no checkpoints (a restarted node starts afresh).
    checkpoint_every: int = _REFEREE.checkpoint_every
    # Seconds a node that is alive may leave a cycle unanswered before the launcher
    # kills and restarts it (it then catches up from its checkpoint); 0: never.
    # Below lockstep_timeout, which ends the wait for it.
    restart_silent: float = 15.0

    def __post_init__(self) -> None:
        try:  # /m2 as given, or m2: stored as /m2
            object.__setattr__(self, "namespace", check_namespace(str(self.namespace)))
        except ValueError as exc:
            raise ConfigError(f"namespace: {exc}") from None
        unknown = [n for n in self.nodes if n not in NODE_PARTS]
        require(not unknown and bool(self.nodes),
                f"nodes must list some of {', '.join(NODE_PARTS)}, got "
                f"{', '.join(map(str, self.nodes)) or 'none'}")
        require(self.checkpoint_every == 0 or RefereeParams.spec("checkpoint_every").contains(
            self.checkpoint_every), f"checkpoint_every must be 0 (none) or in "
            f"{RefereeParams.spec('checkpoint_every').limits_text()} cycles")
        require(self.restart_silent >= 0, f"restart_silent must be >= 0 s (0: never), got "
                                          f"{self.restart_silent}")
        require(not self.record or "referee" in self.nodes,
                "record needs the referee among the nodes (the recorder runs beside it)")
        require_in_range(self.seed, RefereeParams.spec("seed"))
        require(self.home in PlayerParams.spec("team").choice_list(),
                f"home: {unknown_team_text(self.home)}")
        require(self.away in away_teams(), f"away: {unknown_team_text(self.away, away=True)}")
        modes = RefereeParams.spec("mode").choice_list()
        require(self.mode in modes, f"mode must be {' or '.join(modes)}, got {self.mode!r}")
        require_in_range(self.max_cycles, RefereeParams.spec("max_cycles"),
                         note=" (0: no limit)")
        for key in ("lockstep_timeout", "startup_timeout", "cycle_period"):
            require_in_range(getattr(self, key), RefereeParams.spec(key), unit=" s")
        lo, hi = UNUM_RANGE
        require(len(set(self.players)) == len(self.players)
                and all(lo <= u <= hi for u in self.players),
                f"players must be distinct uniform numbers {lo}..{hi}")
        require(bool(self.players),
                f"players must list at least one uniform number ({lo}..{hi})")
        require(self.respawn >= 0, f"respawn must be >= 0 (0: never), got {self.respawn}")
        require(self.players_per_process in (1, 11), "players_per_process must be 1 or 11")
        require(self.node_scheduling in ("batch", "normal"),
                f"node_scheduling must be batch or normal, got {self.node_scheduling!r}")
        require(self.ros_domain_id is None or 0 <= self.ros_domain_id <= DOMAIN_ID_MAX,
                f"ros_domain_id must be in 0..{DOMAIN_ID_MAX}")
        require(self.sigint_timeout >= 0 and self.sigterm_timeout >= 0,
                "stop time-outs must be >= 0")
        require(self.learning is None or isinstance(self.learning, str | dict),
                "learning must be a learner YAML file or a mapping of learner settings")
        require((self.policy_in is None and not self.reset_trace) or self.home == "psp",
                f"policy_in and reset_trace apply to a psp home team, not to {self.home!r}")
        require(not self.reset_trace or self.policy_in is not None,
                "reset_trace needs a policy_in")
        if self.pool is not None or self.learning is not None:
            from psp_ros.teams.factory import PLANNING_TEAMS

            require(self.home in PLANNING_TEAMS, f"pool and learning apply to a planning "
                    f"home team ({', '.join(PLANNING_TEAMS)}), not to {self.home!r}")
        require(self.plot_window >= 0, "plot_window must be >= 0 (0: no plot)")

    def runs(self, part: str) -> bool:
        """Whether this launcher starts ``part`` (one of NODE_PARTS) of the match."""
        return part in self.nodes

    def learner_settings(self) -> dict[str, Any] | None:
        """``learning`` as a full learner mapping (None: the defaults); checked."""
        from psp_ros.learning import load_learner_config
        from psp_ros.learning.config import default_learning

        if self.learning is None:
            return None
        if isinstance(self.learning, str):
            return load_yaml(self.learning)
        data = default_learning(self.learning)
        load_learner_config(data)  # ConfigError now, not in 11 nodes later
        return data


def require_in_range(value: Any, spec: ParamSpec, unit: str = "", note: str = "") -> None:
    """ConfigError unless ``value`` is inside the range of the node parameter ``spec``:
    ``max_cycles must be in 0..1000000000 (0: no limit), got -1``."""
    require(spec.contains(value),
            f"{spec.name} must be in {spec.limits_text()}{unit}{note}, got {value}")


def load_match_config(path: str | Path | None, **overrides: Any) -> MatchLaunchConfig:
    """Read a match YAML (None: defaults); ``overrides`` (not None) replace its keys."""
    data = load_yaml(path) if path is not None else {}
    where = str(path or "match")
    given = {k: v for k, v in overrides.items() if v is not None}
    if given:  # the file alone first: then an error in the merge is the options' own
        from_mapping(MatchLaunchConfig, data, where)
        options = ", ".join(f"--{k.replace('_', '-')} {v}" for k, v in given.items())
        where = f"{where} with {options}"
    cfg = from_mapping(MatchLaunchConfig, {**data, **given}, where)
    if cfg.pool:
        from psp_ros.args import user_path

        cfg = dataclasses.replace(cfg, pool=str(user_path(cfg.pool)))
    return cfg


def away_teams() -> list[str]:
    """What ``away`` and ``swap-opponent`` take: a registered team, or ``external`` (an
    opponent node of one's own, which the launcher does not start)."""
    return [*OpponentParams.spec("team").choice_list(), EXTERNAL]


def unknown_team_text(name: str, away: bool = False) -> str:
    """``unknown team 'x' (did you mean ...?); valid: ...`` (with ``external`` where an
    opponent is meant)."""
    from psp_ros.config import did_you_mean
    from psp_ros.teams import team_names

    names = away_teams() if away else team_names()
    return f"unknown team {name!r}{did_you_mean(name, names)}; valid: {', '.join(names)}"


def check_config(cfg: MatchLaunchConfig) -> None:
    """Problems the nodes would only find after start-up: report them before."""
    if cfg.sim_config and not Path(cfg.sim_config).is_file():
        raise ConfigError(f"sim_config: no such file {cfg.sim_config!r}")
    if cfg.sim_config:  # every node loads it: a bad key or value is one error, now
        from psp_ros.sim.config import load_sim_config

        try:
            load_sim_config(cfg.sim_config)
        except ValueError as exc:  # ConfigError, YAML errors: file, key and what is wrong
            raise ConfigError(f"sim_config: {exc}") from None
    if cfg.pool and not Path(cfg.pool).exists():
        from psp_ros.args import not_found_text

        raise ConfigError(f"pool: {not_found_text('plan pool', cfg.pool)}")
    if isinstance(cfg.learning, str) and not Path(cfg.learning).is_file():
        raise ConfigError(f"learning: no such file {cfg.learning!r}")
    if cfg.policy_in and not Path(cfg.policy_in).is_file():
        raise ConfigError(f"policy_in: no such file {cfg.policy_in!r}")
    settings = cfg.learner_settings()
    from psp_ros.teams.factory import PLANNING_TEAMS

    if cfg.home in PLANNING_TEAMS:
        check_home_team(cfg, settings)


def check_home_team(cfg: MatchLaunchConfig, settings: dict[str, Any] | None) -> None:
    """Build the planning home team once, as every player node will: a plan pool that
    does not parse, or a saved policy that does not fit it, is one error now, not 11
    player processes failing (and being respawned) while the referee waits for them."""
    from psp_ros.learning import load_learner_config
    from psp_ros.ros.brain import HOME_STREAM, team_stream
    from psp_ros.sim.config import load_sim_config
    from psp_ros.teams import build_team

    try:
        build_team(cfg.home, load_sim_config(cfg.sim_config),
                   team_stream(cfg.seed, HOME_STREAM), pool=cfg.pool or None,
                   policy=cfg.policy_in or None, reset_trace=cfg.reset_trace,
                   learning=load_learner_config(settings) if settings else None)
    except ValueError as exc:  # PlanError, ConfigError: file, line and what is wrong
        raise ConfigError(f"home team {cfg.home!r}: {exc}") from None


# What a launch leaves in its run folder that another one would write over or delete.
RUN_MARKS = ("children.json", "summary.json", "policy_player_*.yaml", "bag")


def check_run_dir(run_dir: Path) -> None:
    """ConfigError if ``run_dir`` is not a folder a launch may use: a file, or the folder
    of an earlier run (a new launch would write over its summary, logs and bag, and
    delete its learned policies, which a ``policy_in`` may be reading)."""
    if not run_dir.exists():
        return
    if not run_dir.is_dir():
        raise ConfigError(f"--run-dir {run_dir}: is a file, not a folder")
    found = [m for m in RUN_MARKS if any(run_dir.glob(m))]
    if found:
        raise ConfigError(f"--run-dir {run_dir}: holds an earlier run ({', '.join(found)}), "
                          f"which this launch would write over: give a new folder (or "
                          f"none, for runs/<timestamp>/), or delete that one")


def default_run_dir() -> Path:
    return Path("runs") / datetime.now().strftime("%Y%m%d-%H%M%S-%f")
