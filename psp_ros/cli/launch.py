"""``psp-ros launch MATCH.yaml`` and ``psp-ros swap-opponent NAME``: the distributed match.

The launcher starts the referee, the player processes (11, or one process hosting
11 nodes with ``--players-per-process 11``) and the opponent as child processes,
each leading its own process group, with its stdout/stderr in ``RUN_DIR/NAME.log``
and its parameters in a generated ``RUN_DIR/NAME.yaml`` (``--params-file``). It shows
a live status line from the referee's ``/diagnostics`` (1 Hz) and, when the home
team is a planning team, the players' PlanStatus (theta, and whether the 11 learners
agree). It ends when the referee reports TIME_OVER and exits, then prints the
referee's summary, the final theta and the agreement check of the players' final
statuses (``RUN_DIR/final_status_player_N.json``), and writes ``RUN_DIR/goal_rate.png``
(goals per 100 s per window of simulated time, both teams).

No orphans: the children arm PR_SET_PDEATHSIG (psp_ros.ros.runtime.die_with_parent),
so even a SIGKILLed launcher takes them down; a normal stop, Ctrl-C or SIGTERM sends
SIGINT, then SIGTERM, then SIGKILL to each child's process group after time-outs.

Swapping the opponent: ``psp-ros swap-opponent opp_b`` publishes the name on
``/psp/launcher/swap``; the launcher stops the running opponent, starts the new one
and answers on ``/psp/launcher/swap_result``. The referee's lockstep wait covers the
gap (each missed cycle counted).
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import dataclasses
import itertools
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any, TextIO

import yaml

from psp_ros.args import given_path
from psp_ros.config import ConfigError, from_mapping, load_yaml, require
from psp_ros.ros import topics
from psp_ros.ros.scheduling import SCHED_ENV
from psp_ros.ros.transport import DOMAIN_ID_MAX, use_default_transport
from psp_ros.sim.state import CYCLE_SECONDS, CYCLES_PER_SECOND, MAX_CYCLES, UNUMS

_POLL_S = 0.25
_ANOTHER_MATCH_WINDOW_S = 15.0  # a launcher looks for another match this long after start
# Before starting anything, how long a launcher looks for a running match. A new
# participant usually hears the others within half a second, but if its first
# announcements go unanswered it hears them at their next periodic announcement, 3 s
# apart in Fast DDS (measured here: 0.35-2.98 s over eight probes of a running match).
_DISCOVERY_S = 3.5


# --- the match file ---------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class MatchLaunchConfig:
    """config/match.yaml: what the launcher starts. Times in wall-clock seconds."""

    # Match seed: every random stream (physics, home, away) is spawned from it.
    seed: int = 1
    # The left (our) team's brain in every player node, and the opponent's.
    home: str = "non-planning"
    away: str = "opp_a"
    # lockstep (step when every command is in; learning, tests) or realtime (100 ms).
    mode: str = "lockstep"
    # Cycles until TIME_OVER (0: until stopped).
    max_cycles: int = 3000
    # Simulator YAML (null: config/sim.yaml); relative paths: from the working directory.
    sim_config: str | None = None
    # Lockstep: seconds to wait for a cycle's commands before no-ops (misses counted).
    lockstep_timeout: float = 1.0
    # Seconds to wait before kick-off for every node to answer once.
    startup_timeout: float = 60.0
    # Realtime mode: seconds per cycle.
    cycle_period: float = CYCLE_SECONDS
    # Uniform numbers that get a player node (the others stand still, uncounted).
    players: tuple[int, ...] = tuple(UNUMS)
    # 1: one process per player; 11: all player nodes in one process.
    players_per_process: int = 1
    # Whether an opponent node runs (false: the right team stands still).
    opponent: bool = True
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
    reset_trace: bool = False
    # Goal-rate plot (RUN_DIR/goal_rate.png): simulated seconds per window; 0: no plot.
    plot_window: float = 30.0
    # ROS_DOMAIN_ID for every node (null: inherit the environment's).
    ros_domain_id: int | None = None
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

    def __post_init__(self) -> None:
        from psp_ros.teams import team_names

        names = team_names()
        require(0 <= self.seed < 2**32, f"seed must be in 0..{2**32 - 1}")
        for key in ("home", "away"):
            require(getattr(self, key) in names,
                    f"{key}: {unknown_team_text(getattr(self, key))}")
        require(self.mode in ("lockstep", "realtime"),
                f"mode must be lockstep or realtime, got {self.mode!r}")
        require(0 <= self.max_cycles <= MAX_CYCLES, f"max_cycles must be in 0..{MAX_CYCLES} "
                                                    f"(0: no limit), got {self.max_cycles}")
        require(0.001 <= self.lockstep_timeout <= 600.0, "lockstep_timeout must be in "
                "[0.001, 600] s")
        require(0.0 <= self.startup_timeout <= 3600.0, "startup_timeout must be in [0, 3600] s")
        require(0.001 <= self.cycle_period <= 10.0, "cycle_period must be in [0.001, 10] s")
        require(len(set(self.players)) == len(self.players)
                and all(1 <= u <= 11 for u in self.players),
                "players must be distinct uniform numbers 1..11")
        require(bool(self.players), "players must list at least one uniform number (1..11)")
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


# --- child processes --------------------------------------------------------------------
@dataclass
class Child:
    """One node process the launcher started; it leads its own process group."""

    name: str
    proc: subprocess.Popen[bytes]
    log_path: Path
    command: list[str]  # how it was started (to start it again)
    reported: bool = False  # its unexpected exit has been reported
    respawns: int = 0

    @property
    def pid(self) -> int:
        return self.proc.pid

    def running(self) -> bool:
        return self.proc.poll() is None


def exit_text(code: int, log_path: Path) -> str:
    """How a node's process ended: "was killed by SIGKILL", or "exited with code N: <the
    last line of its log>" (what a node that stopped said last)."""
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"was killed by {name}"
    return f"exited with code {code}{last_words(log_path)}"


def last_words(log_path: Path, limit: int = 300) -> str:
    """": <the last line of a node's log>" (what a node that stopped said last), or ""."""
    try:
        with log_path.open("rb") as log:
            log.seek(max(0, log.seek(0, os.SEEK_END) - 4096))
            lines = log.read().decode(errors="replace").splitlines()
    except OSError:
        return ""
    last = next((line.strip() for line in reversed(lines) if line.strip()), "")
    return f": {last[:limit]}" if last else ""


def signal_group(child: Child, sig: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(child.pid, sig)  # start_new_session: pgid == pid


def stop_children(children: list[Child], sigint_timeout: float = 5.0,
                  sigterm_timeout: float = 3.0, kill_timeout: float = 3.0) -> None:
    """SIGINT, then SIGTERM, then SIGKILL to every running child's group; bounded waits."""
    for sig, timeout in ((signal.SIGINT, sigint_timeout), (signal.SIGTERM, sigterm_timeout),
                         (signal.SIGKILL, kill_timeout)):
        alive = [c for c in children if c.running()]
        if not alive:
            break
        for c in alive:
            signal_group(c, sig)
        deadline = time.monotonic() + timeout
        for c in alive:
            with contextlib.suppress(subprocess.TimeoutExpired):
                c.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
    for c in children:  # the group may hold grandchildren: make sure none is left
        signal_group(c, signal.SIGKILL)


class Interrupted(Exception):
    """SIGINT, SIGTERM or SIGHUP reached the launcher."""


# --- the launcher -------------------------------------------------------------------------
@dataclass
class Launcher:
    """Starts and supervises the nodes of one match; ``run()`` until TIME_OVER."""

    cfg: MatchLaunchConfig
    run_dir: Path
    out: TextIO = sys.stdout
    status_stream: TextIO | None = sys.stderr  # None: no status line
    children: dict[str, Child] = field(default_factory=dict)
    opponents_started: int = 0

    def __post_init__(self) -> None:
        self._made_run_dir = not self.run_dir.exists()
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.env = dict(os.environ)
        self.env["PSP_ROS_PARENT_PID"] = str(os.getpid())
        self.env["PYTHONUNBUFFERED"] = "1"
        self.env["PYTHONFAULTHANDLER"] = "1"  # a crash leaves its Python stack in the log
        use_default_transport(self.env)
        if self.cfg.ros_domain_id is not None:
            self.env["ROS_DOMAIN_ID"] = str(self.cfg.ros_domain_id)
        self.summary_path = self.run_dir / "summary.json"
        self.plot_path = self.run_dir / "goal_rate.png"
        self._retired: list[Child] = []
        self._stop_signal: int | None = None
        # (the referee's last reported cycle when asked, new team) of every swap
        self.swaps: list[tuple[int | None, str]] = []

    # --- processes ------------------------------------------------------------------
    def _params(self, name: str, params: dict[str, Any]) -> Path:
        path = self.run_dir / f"{name}.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}, sort_keys=False))
        return path

    def _learning_file(self) -> str:
        """The learner YAML the players load ("" for config/learning.yaml)."""
        data = self.cfg.learner_settings()
        if data is None:
            return ""
        path = self.run_dir / "learning.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return str(path.resolve())

    def _common(self) -> dict[str, Any]:
        sim = self.cfg.sim_config
        return {"seed": self.cfg.seed,
                "sim_config": str(Path(sim).resolve()) if sim else ""}

    def spawn(self, name: str, module: str, params: dict[str, Any],
              extra: list[str] | None = None) -> Child:
        params_file = self._params(name, params)
        log_path = self.run_dir / f"{name}.log"
        cmd = [sys.executable, "-m", module, *(extra or []), "--ros-args", "--params-file",
               str(params_file)]
        child = Child(name, self._popen(name, cmd, log_path, "wb"), log_path, cmd)
        self.children[name] = child
        self._write_children()
        return child

    def env_for(self, name: str) -> dict[str, str]:
        """The environment of node process ``name``: the players and opponents get the
        match's ``node_scheduling``, the referee the normal policy."""
        env = dict(self.env)
        env.pop(SCHED_ENV, None)
        if self.cfg.record and name != "recorder":
            from psp_ros.ros.qos import RECORDING_WRITER_DEPTH, WRITER_DEPTH_ENV

            env[WRITER_DEPTH_ENV] = str(RECORDING_WRITER_DEPTH)
        if name != "referee" and self.cfg.node_scheduling == "batch":
            env[SCHED_ENV] = "batch"
        return env

    def _popen(self, name: str, cmd: list[str], log_path: Path, mode: str
               ) -> subprocess.Popen[bytes]:
        with log_path.open(mode) as log:
            return subprocess.Popen(cmd, env=self.env_for(name), stdin=subprocess.DEVNULL,
                                    stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True)

    def respawn(self, child: Child) -> bool:
        """Start a crashed node again (same command, log appended); False if it may not.

        A node that refused its configuration (exit code 2) would refuse it again."""
        from psp_ros.ros.runtime import EXIT_CONFIG

        if child.respawns >= self.cfg.respawn or child.proc.returncode == EXIT_CONFIG \
                or child.name == "recorder":  # a new one would lose the bag so far
            return False
        self._retired.append(Child(child.name, child.proc, child.log_path, child.command,
                                   reported=True))
        with child.log_path.open("ab") as log:
            log.write(f"\n--- respawned after exit code {child.proc.returncode} ---\n".encode())
        child.proc = self._popen(child.name, child.command, child.log_path, "ab")
        child.respawns += 1
        child.reported = False
        self._write_children()
        return True

    def _write_children(self) -> None:
        data = {c.name: c.pid for c in [*self._retired, *self.children.values()]}
        tmp = self.run_dir / "children.json.tmp"
        tmp.write_text(json.dumps({"launcher": os.getpid(), "children": data}))
        tmp.replace(self.run_dir / "children.json")

    def start(self) -> None:
        """Start every node: referee first (it waits for the others before kick-off);
        with ``record``, the recorder before it."""
        c = self.cfg
        common = self._common()
        self.summary_path.unlink(missing_ok=True)
        # The referee waits for this recorder (its node is named after its pid), not for
        # any other one that may run beside the match.
        recorder = topics.recorder_node(self.start_recorder().pid) if c.record else ""
        self.spawn("referee", "psp_ros.ros.referee_node", {
            **common, "mode": c.mode, "max_cycles": c.max_cycles,
            "lockstep_timeout": c.lockstep_timeout, "startup_timeout": c.startup_timeout,
            "cycle_period": c.cycle_period, "left_unums": list(c.players),
            "expect_opponent": c.opponent, "summary_path": str(self.summary_path),
            "wait_for_recorder": recorder})
        for pattern in ("final_status_player_*.json", "policy_player_*.yaml"):
            for old in self.run_dir.glob(pattern):
                old.unlink()
        player = {**common, "team": c.home,
                  "pool": str(Path(c.pool).resolve()) if c.pool else "",
                  "learning": self._learning_file(),
                  "policy_in": str(Path(c.policy_in).resolve()) if c.policy_in else "",
                  "reset_trace": c.reset_trace,
                  "final_status_dir": str(self.run_dir.resolve())}
        if c.players_per_process == 11:
            if c.players:
                self.spawn("players", "psp_ros.ros.players_node", player,
                           ["--unums", ",".join(str(u) for u in c.players)])
        else:
            for u in c.players:
                self.spawn(f"player_{u}", "psp_ros.ros.player_node", {**player, "unum": u},
                           ["--unum", str(u)])
        if c.opponent:
            self.start_opponent(c.away)

    def _another_match_before_start(self, context: Any) -> bool:
        """Is a match already running in our domain? Then say so and start nothing.

        A newcomer's nodes would hear the other match's world states and answer them,
        racing that match's own players; refusing before any child starts leaves the
        other match alone. It costs every launch ``_DISCOVERY_S`` when no other match is
        there. Matches started at the same moment are still caught by the monitor's
        check in the first ``_ANOTHER_MATCH_WINDOW_S`` seconds (both stop).
        """
        import rclpy

        node = rclpy.create_node(f"psp_launch_probe_{os.getpid()}", context=context,
                                 start_parameter_services=False, enable_rosout=False)
        try:
            deadline = time.monotonic() + _DISCOVERY_S
            while time.monotonic() < deadline:
                if world_state_publishers(node):
                    self.say(another_match_text(
                        self.env, f"a node publishes {topics.WORLD_STATE}; nothing was "
                                  f"started"))
                    return True
                time.sleep(0.05)
            return False
        finally:
            node.destroy_node()

    @property
    def bag_path(self) -> Path:
        return self.run_dir / "bag"

    def start_recorder(self) -> Child:
        """``psp-ros bag record`` of the match's topics into RUN_DIR/bag. (``psp-ros
        launch`` refuses a run folder that holds an earlier run; a caller of the class
        that gives one, as the bench's rounds could, gets its bag replaced.)"""
        if self.bag_path.exists():
            shutil.rmtree(self.bag_path)
        log_path = self.run_dir / "recorder.log"
        # --drain: it is stopped after the nodes, and writes all they sent.
        cmd = [sys.executable, "-m", "psp_ros.cli.main", "bag", "record", "--drain", "-o",
               str(self.bag_path)]
        child = Child("recorder", self._popen("recorder", cmd, log_path, "wb"), log_path, cmd)
        self.children["recorder"] = child
        self._write_children()
        return child

    def start_opponent(self, team: str) -> Child:
        self.opponents_started += 1
        name = "opponent" if self.opponents_started == 1 else \
            f"opponent_{self.opponents_started}"
        return self.spawn(name, "psp_ros.ros.opponent_node", {**self._common(), "team": team})

    def swap_opponent(self, team: str, at_cycle: int | None = None) -> str:
        """Stop the running opponent, start ``team`` in its place; a one-line result.

        ``at_cycle``: the match's cycle as last reported when the swap was asked for
        (the goal-rate plot marks the swap at the opponent's gap that follows it)."""
        from psp_ros.teams import team_names

        if team not in team_names():
            return f"error: {unknown_team_text(team)}"
        old = [n for n in self.children if n.startswith("opponent")]
        for name in old:
            child = self.children.pop(name)
            self._retired.append(child)
            stop_children([child], sigint_timeout=3.0, sigterm_timeout=2.0)
        new = self.start_opponent(team)
        self.swaps.append((at_cycle, team))
        when = "" if at_cycle is None else \
            f" (asked at cycle {at_cycle}; it plays from the first cycle it answers)"
        self.say(f"opponent swapped{when}: {team} (pid {new.pid}, log {new.log_path.name})")
        return f"ok {team}"

    def stop(self) -> None:
        """Stop every node, the recorder last (it records until the others have gone)."""
        nodes = [c for c in [*self.children.values(), *self._retired] if c.name != "recorder"]
        stop_children(nodes, self.cfg.sigint_timeout, self.cfg.sigterm_timeout)
        recorder = self.children.get("recorder")
        if recorder is not None:
            stop_children([recorder], self.cfg.sigint_timeout, self.cfg.sigterm_timeout)

    def remove_shm_leftovers(self) -> None:
        """Remove the Fast DDS shared-memory files of processes that died (a crashed or
        killed node's, this match's or an earlier one's: psp_ros.ros.shm); say how many."""
        from psp_ros.ros.shm import SHM_DIR, remove_leftovers

        removed = remove_leftovers()
        if removed:
            self.say(f"shared memory: removed {removed} files that processes which died "
                     f"had left in {SHM_DIR}")

    # --- run -------------------------------------------------------------------------
    def say(self, text: str) -> None:
        self._clear_status()
        print(text, file=self.out, flush=True)

    def run(self) -> tuple[int, dict[str, Any] | None]:
        """Start the match and supervise it; (exit code, referee summary or None)."""
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM,
                                                      signal.SIGHUP)}

        def on_signal(signum: int, _frame: Any) -> None:
            self._stop_signal = signum

        for s in previous:
            signal.signal(s, on_signal)
        atexit.register(self._kill_all)
        use_default_transport()  # the launcher's own node, as its children
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=self.cfg.ros_domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        monitor = None
        try:
            if self._another_match_before_start(context):
                if self._made_run_dir:  # nothing was started: leave no empty run folder
                    with contextlib.suppress(OSError):
                        self.run_dir.rmdir()
                return 1, None
            self.start()
            self.say(f"run folder: {self.run_dir}  ({len(self.children)} processes)")
            monitor = _Monitor(self, context)
            code = monitor.spin()
            monitor.destroy()
            monitor = None
            self.stop()  # a referee stopped early writes its summary as it exits
            self.remove_shm_leftovers()
            summary = self.read_summary()
            if summary is not None:
                self.say(format_summary(summary))
                for (cycle, team), (asked, _) in zip(swap_cycles(summary, self.swaps),
                                                     self.swaps, strict=True):
                    # The swap line above gave the cycle it was asked near; this is the
                    # first the new opponent answered, where the plot marks it (known
                    # when the opponents' answers had a gap: not when the lockstep wait
                    # covered the new one's start).
                    if cycle != (asked or 0):
                        self.say(f"opponent {team} played from cycle {cycle}")
                if not self.report_learners(summary) and code == 0:
                    code = 1
                self.report_plot(summary)
                if not self.report_bag() and code == 0:
                    code = 1  # asked for a recording, and there is none to read
                print(json.dumps(summary), file=self.out, flush=True)
            elif code == 0:
                code = 1
            return code, summary
        finally:
            self._clear_status()
            if monitor is not None:
                monitor.destroy()
            rclpy.try_shutdown(context=context)
            self.stop()
            atexit.unregister(self._kill_all)
            for s, h in previous.items():
                signal.signal(s, h)

    def final_agreement(self) -> Any:
        """The Agreement of the players' final statuses (files), else of the live board."""
        from psp_ros.ros.status import Agreement, read_final_statuses

        finals = read_final_statuses(self.run_dir, self.cfg.players)
        board = self._board
        live = board is not None and board.latest is not None
        if finals:
            cycles = sorted({int(r.get("cycle", -1)) for r in finals.values()})
            if len(cycles) > 1 and live:
                # Stopped mid-match: a player's learner state moves every cycle, so
                # players that stopped a cycle apart differ; compare what each
                # published at the last decision they all reached.
                self.say(f"stopped before the end, the players at cycles {cycles[0]}-"
                         f"{cycles[-1]}: checking the last decision all of them reported")
                return board.agreement()
            return Agreement(tuple(self.cfg.players), finals)
        if live:
            return board.agreement()
        return None

    @property
    def learns(self) -> bool:
        """Whether the home players learn (psp): random-plans has a status, no theta."""
        return self.cfg.home == "psp"

    def report_learners(self, summary: dict[str, Any]) -> bool:
        """Print the final theta and whether the learners agree; False if they do not.

        Nothing to say (True) when the home team has no learner status. A match that
        reached TIME_OVER must end with every player at the same decision and digest.
        """
        agreement = self.final_agreement()
        if agreement is None:
            return True
        from psp_ros.ros.status import theta_text

        if self.learns:
            # theta moves every update_every cycles, the live line's at each decision:
            # say which moment this one is (the end, or the last decision all reported).
            records = agreement.statuses.values()
            cycles = {int(r.get("cycle", -1)) for r in records}
            when = (f"at the end (cycle {cycles.pop()})"
                    if len(cycles) == 1 and all("time_over" in r for r in records)
                    else f"at decision {agreement.decision_index}")
            theta = agreement.theta()
            self.say(f"theta {when}: {theta_text(theta, 6) if theta is not None else '?'}")
        self.say(agreement.text())
        policies = sorted(self.run_dir.glob("policy_player_*.yaml"))
        if policies:
            when = "" if summary.get("time_over", False) else \
                ", each at its player's last cycle (stopped before TIME_OVER)"
            self.say(f"policies: {self.run_dir / 'policy_player_N.yaml'} ({len(policies)} "
                     f"files{when}); psp-ros match --policy-in or policy_in: reads one")
        return agreement.agree or not summary.get("time_over", False)

    def report_plot(self, summary: dict[str, Any]) -> None:
        if self.cfg.plot_window <= 0 or not summary.get("cycles"):
            return
        try:
            plot_goal_rate(summary, self.plot_path, self.cfg.plot_window,
                           (self.cfg.home, self.cfg.away), swaps=self.swaps)
        except Exception as exc:  # a plot must never cost the match's result
            self.say(f"goal-rate plot not written: {type(exc).__name__}: {exc}")
            return
        self.say(f"goal-rate plot: {self.plot_path}")

    def report_bag(self) -> bool:
        """The recorder's own account of the bag (it has stopped by now), if recording;
        False when it ended without closing one (a killed recorder leaves no readable
        bag: rosbags writes the bag's index and metadata.yaml when it closes)."""
        recorder = self.children.get("recorder")
        if recorder is None:
            return True
        text = recorder.log_path.read_text(errors="replace")
        at = text.rfind("bag: ")
        if at < 0 or not (self.bag_path / "metadata.yaml").is_file():
            self.say(f"error: the recorder ended without closing its bag (exit code "
                     f"{recorder.proc.returncode}{last_words(recorder.log_path)}): "
                     f"{self.bag_path} is not readable; see {recorder.log_path}")
            return False
        self.say(text[at:].rstrip() + f"\n  (psp-ros bag info {self.bag_path})")
        return True

    def _kill_all(self) -> None:
        for c in [*self.children.values(), *self._retired]:
            signal_group(c, signal.SIGKILL)

    def read_summary(self) -> dict[str, Any] | None:
        try:
            return json.loads(self.summary_path.read_text())
        except (OSError, ValueError):
            return None

    _status_shown = False
    _board: Any = None

    def show_status(self, text: str) -> None:
        stream = self.status_stream
        if stream is None:
            return
        if stream.isatty():
            stream.write("\r\x1b[K" + text)
            stream.flush()
            self._status_shown = True
        else:
            print(text, file=stream, flush=True)

    def _clear_status(self) -> None:
        if self._status_shown and self.status_stream is not None:
            self.status_stream.write("\r\x1b[K")
            self.status_stream.flush()
            self._status_shown = False


class _Monitor:
    """The launcher's own node: status line, swap requests, child supervision."""

    def __init__(self, launcher: Launcher, context: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from rclpy.task import Future
        from std_msgs.msg import String

        from psp_ros.ros import qos, topics
        from psp_ros.ros.runtime import make_executor

        self.launcher = launcher
        self.node = Node(topics.LAUNCHER_NODE, namespace=topics.NAMESPACE, context=context)
        self.executor = make_executor(context=context)
        self.executor.add_node(self.node)
        self.done = Future()
        self.code = 0
        self._diag: dict[str, str] = {}
        self._since_swap: tuple[int, int, int] | None = None  # (cycle, score) at the last
        self._String = String
        from psp_ros_msgs.msg import PlanStatus

        from psp_ros.ros.status import StatusBoard

        self.board = StatusBoard(launcher.cfg.players)
        launcher._board = self.board
        for unum in launcher.cfg.players:
            self.node.create_subscription(PlanStatus, topics.player_status(unum),
                                          self._on_status, qos.STATUS_SUB_QOS)
        # The status line comes from /diagnostics (1 Hz), not from /psp/world_state: a
        # reader of the per-cycle stream costs the referee one more send every cycle
        # and this process a wake-up per cycle, on a machine whose cores the match needs.
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diag,
                                      qos.DIAGNOSTICS_QOS)
        self.node.create_subscription(String, topics.SWAP_REQUEST, self._on_swap,
                                      qos.CONTROL_QOS)
        self._swap_result = self.node.create_publisher(String, topics.SWAP_RESULT,
                                                       qos.CONTROL_QOS)
        self._started = time.monotonic()
        self._last_graph_check = 0.0
        self._status_every = 0.5 if (launcher.status_stream is not None
                                     and launcher.status_stream.isatty()) else 5.0
        self._last_status = 0.0
        self._warned_publishers = False
        self.node.create_timer(_POLL_S, self._tick)

    def _on_status(self, msg: Any) -> None:
        from psp_ros.ros.status import status_from_msg

        self.board.add(status_from_msg(msg))

    def _on_diag(self, msg: Any) -> None:
        for status in msg.status:
            if status.name == "psp_ros: referee":
                self._diag = {kv.key: kv.value for kv in status.values}

    def _on_swap(self, msg: Any) -> None:
        try:
            cycle: int | None = int(self._diag["cycle"])
        except (KeyError, ValueError):
            cycle = None  # before the referee's first /diagnostics
        result = self.launcher.swap_opponent(msg.data.strip(), at_cycle=cycle)
        if result.startswith("ok") and cycle is not None:
            with contextlib.suppress(KeyError, ValueError):
                self._since_swap = (cycle, int(self._diag["score_left"]),
                                    int(self._diag["score_right"]))
        self._swap_result.publish(self._String(data=result))

    def _tick(self) -> None:
        launcher = self.launcher
        if launcher._stop_signal is not None:
            launcher.say(f"stopping (signal {signal.Signals(launcher._stop_signal).name})")
            self.code = 128 + launcher._stop_signal
            self.done.set_result(True)
            return
        from psp_ros.ros.runtime import EXIT_CONFIG

        referee = launcher.children.get("referee")
        for child in launcher.children.values():
            if not child.running() and not child.reported and child is not referee:
                child.reported = True
                code = child.proc.returncode
                if code == EXIT_CONFIG:
                    # It refused its parameters, and would again: without it the match
                    # would only play on with no-ops, a lockstep timeout a cycle.
                    launcher.say(f"error: {child.name} refused its configuration"
                                 f"{last_words(child.log_path)}; stopping the match (see "
                                 f"{child.log_path})")
                    self.code = EXIT_CONFIG
                    self.done.set_result(True)
                    return
                if code != 0:
                    launcher.say(f"{child.name} {exit_text(code, child.log_path)}; see "
                                 f"{child.log_path}")
                    if launcher.respawn(child):
                        launcher.say(f"{child.name} started again ({child.respawns} of "
                                     f"{launcher.cfg.respawn})")
        if self._recorder_gone_before_kick_off():
            self.code = 1
            self.done.set_result(True)
            return
        if referee is not None and not referee.running():
            self.code = referee.proc.returncode
            if self.code != 0:
                launcher.say(f"referee {exit_text(self.code, referee.log_path)}; see "
                             f"{referee.log_path}")
            self.done.set_result(True)
            return
        now = time.monotonic()
        if now - self._started < _ANOTHER_MATCH_WINDOW_S \
                and now - self._last_graph_check >= 1.0:
            self._last_graph_check = now
            if self._another_match():
                self.code = 1
                self.done.set_result(True)
                return
        self._warn_other_publishers()
        if now - self._last_status >= self._status_every:
            self._last_status = now
            line = self.status_line()
            if line:
                launcher.show_status(line)

    def _recorder_gone_before_kick_off(self) -> bool:
        """Whether the recorder has ended while the referee still waits for it to kick
        off: it would wait ``startup_timeout`` for nothing, then play a match whose
        recording was asked for and will not be made. (A recorder that ends after the
        kick-off leaves the match to go on: the launch then exits 1, saying why.)"""
        recorder = self.launcher.children.get("recorder")
        if recorder is None or recorder.running() or self._diag.get("cycle", "0") != "0":
            return False
        self.launcher.say(f"error: the recorder ended before the kick-off (exit code "
                          f"{recorder.proc.returncode}), so the match cannot be recorded "
                          f"from cycle 0: stopping (`--no-record` plays without a recording)")
        return True

    def _warn_other_publishers(self) -> None:
        """Once, when the referee reports that another node publishes the world state
        (after our first seconds a match goes on, but the players follow whichever
        cycle is newest)."""
        try:
            publishers = int(self._diag.get("world_state_publishers", "1"))
        except ValueError:
            return
        if publishers > 1 and not self._warned_publishers:
            self._warned_publishers = True
            from psp_ros.ros.transport import domain_shown

            self.launcher.say(
                f"warning: {publishers} publishers of {topics.WORLD_STATE}: another "
                f"referee or a bag replay is in ROS_DOMAIN_ID "
                f"{domain_shown(self.launcher.env)}; {topics.RIVAL_WORLD_STATE}")

    def _another_match(self) -> bool:
        """In our first seconds: does a second node publish the world state (another
        match here)?

        Two matches in one ROS domain hear each other's topics, and the one starting
        stalls; it stops with a message instead. Only a launcher in its first
        ``_ANOTHER_MATCH_WINDOW_S`` seconds looks (discovery takes a second or two), so
        a match that has been running longer never stops for a newcomer. (Waiting for
        our own kick-off instead was not enough: the newcomer's players can answer, and
        its referee kick off, before the other referee has been discovered.)
        """
        publishers = world_state_publishers(self.node)
        if publishers < 2:
            return False
        self.launcher.say(another_match_text(
            self.launcher.env, f"{publishers} publishers of {topics.WORLD_STATE}"))
        return True

    def status_line(self) -> str | None:
        """The live status line, from the referee's last /diagnostics (None before it)."""
        d = self._diag
        try:
            cycle, left, right = (int(d[k]) for k in ("cycle", "score_left", "score_right"))
        except (KeyError, ValueError):
            return None
        from psp_ros.experiments.match import goals_per_100s

        swaps = self.launcher.swaps
        opponent = swaps[-1][1] if swaps else self.launcher.cfg.away
        parts = [
            f"cycle {cycle} ({cycle / CYCLES_PER_SECOND:.0f} s)",
            d.get("play_mode", "?"),
            f"score {left}-{right} v {opponent}",
        ]
        since = self._since_swap
        if since is None or cycle <= since[0]:
            parts.append(f"goals/100s {goals_per_100s(left, cycle):.2f}-"
                         f"{goals_per_100s(right, cycle):.2f}")
        else:  # the rate against the opponent now on, not both together
            c0, l0, r0 = since
            parts.append(f"goals/100s since the swap {goals_per_100s(left - l0, cycle - c0):.2f}"
                         f"-{goals_per_100s(right - r0, cycle - c0):.2f}")
        latest = self.board.latest
        if latest is not None:
            from psp_ros.ros.status import theta_text

            if self.launcher.learns:  # random-plans reports decisions, but learns nothing
                # as of the last decision (PlanStatus): the summary's is the final one
                parts.append(f"theta@{latest['decision_index']} "
                             f"{theta_text(latest['theta'], 3)}")
            parts.append(self.board.agreement().brief())
        parts.append(f"misses {d.get('misses_total', '?')}")
        parts.append(f"{d.get('cycles_per_second', '?')} cycles/s")
        return "  ".join(parts)

    def spin(self) -> int:
        from psp_ros.ros.runtime import spin_until

        spin_until(self.executor, self.done)
        return self.code

    def destroy(self) -> None:
        with contextlib.suppress(Exception):
            self.executor.shutdown()
        with contextlib.suppress(Exception):
            self.node.destroy_node()


GOALS_SHOWN = 12  # a long match's goals line names the first and last few


def goals_text(goals: list[list[Any]]) -> str:
    """``goals: 354 left, 569 left, ...`` (cycle and scorer); a long list is cut in the
    middle, with the count (every goal is in summary.json)."""
    named = [f"{c} {side}" for c, side in goals]
    if len(named) > GOALS_SHOWN:
        half = GOALS_SHOWN // 2
        named = [*named[:half], f"... {len(goals) - GOALS_SHOWN} more (summary.json) ...",
                 *named[-half:]]
    return f"goals: {', '.join(named) or 'none'}" + (f" ({len(goals)})" if goals else "")


def format_summary(s: dict[str, Any]) -> str:
    """The referee's summary for a human (the JSON line follows it)."""
    cycles = s.get("cycles", 0)
    score = s.get("score", [0, 0])
    rate = [100.0 * g / (cycles / CYCLES_PER_SECOND) if cycles else 0.0 for g in score]
    misses = s.get("misses", {})
    dropped = {k: v for k, v in s.get("dropped", {}).items() if v}
    lines = [
        f"final: {score[0]} - {score[1]} after {cycles} cycles "
        f"({cycles / CYCLES_PER_SECOND:.0f} s simulated, seed {s.get('seed')}, "
        f"{s.get('mode')}); goals per 100 s {rate[0]:.2f} - {rate[1]:.2f}",
        goals_text(s.get("goals", [])),
        f"misses: {misses.get('total', 0)} in {misses.get('cycles', 0)} cycles; dropped "
        f"messages: {', '.join(f'{k} {v}' for k, v in dropped.items()) or 'none'}; "
        f"answers to republished cycles: {s.get('repeats', 0)} (late answers to a cycle "
        f"the referee sent again, not errors)",
        "commands: " + ", ".join(f"{k} {v}" for k, v in s.get("command_stats", {}).items()),
        f"speed: {s.get('cycles_per_second', 0)} cycles/s over {s.get('wall_seconds', 0)} s",
    ]
    return "\n".join(lines)


def goal_rate_windows(summary: dict[str, Any], window_s: float
                      ) -> tuple[list[float], list[float], list[float]]:
    """(window edges in simulated minutes, left rates, right rates): goals per 100 s.

    Windows of ``window_s`` simulated seconds from kick-off; the rest of the match
    is a last, shorter window (merged into the one before if under half a window),
    its rate taken over its own length. A goal counts in the window of the cycle it
    was scored (start < cycle <= end).
    """
    from psp_ros.experiments.metrics import goals_in_windows, goals_per_100s

    cycles = int(summary.get("cycles", 0))
    if cycles <= 0:
        return [0.0], [], []
    width = max(1, round(window_s * CYCLES_PER_SECOND))
    edges = [*range(0, cycles, width), cycles]
    if len(edges) > 2 and edges[-1] - edges[-2] < width / 2:
        del edges[-2]
    goals = summary.get("goals", [])
    rates = {}
    for side in ("left", "right"):
        counts = goals_in_windows([c for c, s in goals if s == side], edges)
        rates[side] = [goals_per_100s(n, hi - lo)
                       for n, (lo, hi) in zip(counts, itertools.pairwise(edges), strict=True)]
    minutes = [e / CYCLES_PER_SECOND / 60.0 for e in edges]
    return minutes, rates["left"], rates["right"]


def swap_cycles(summary: dict[str, Any], swaps: Sequence[tuple[int | None, str]]
                ) -> list[tuple[int, str]]:
    """(cycle, team) of each swap: the first cycle the new opponent answered, i.e. the
    end of the first gap in the opponent's answers (the referee's ``right_gaps``) that
    ends at or after the cycle the swap was asked at and begins before the next swap
    was asked; the asked-at cycle itself (0 if unknown) when no such gap is there (a
    lockstep wait long enough to cover the new opponent's start leaves none)."""
    gaps = summary.get("misses", {}).get("right_gaps", [])
    asked = [0 if cycle is None else cycle for cycle, _ in swaps]
    out, used = [], 0
    for i, (_, team) in enumerate(swaps):
        until = asked[i + 1] if i + 1 < len(swaps) else math.inf
        k = next((k for k in range(used, len(gaps))
                  if gaps[k][1] >= asked[i] and gaps[k][0] < until), None)
        if k is None:
            out.append((asked[i], team))
        else:
            out.append((int(gaps[k][1]) + 1, team))
            used = k + 1
    return out


def plot_goal_rate(summary: dict[str, Any], path: Path, window_s: float = 30.0,
                   names: tuple[str, str] = ("left", "right"),
                   swaps: Sequence[tuple[int | None, str]] = ()) -> Path:
    """Write the goal rate over the match (both teams) as a PNG; matplotlib, Agg.

    ``swaps`` (the launcher's: asked-at cycle, new team) are marked where each new
    opponent took over, and the right side's label names every opponent in turn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    minutes, left, right = goal_rate_windows(summary, window_s)
    score = summary.get("score", [0, 0])
    marks = swap_cycles(summary, swaps)
    away = " → ".join([names[1], *(team for _, team in marks)])
    fig, ax = plt.subplots(figsize=(8, 4), dpi=100)
    try:
        for rates, name, side, goals in ((left, names[0], "left", score[0]),
                                         (right, away, "right", score[1])):
            ax.stairs(rates, minutes, linewidth=2,
                      label=f"{name} ({side}): {goals} goal{'' if goals == 1 else 's'}")
        for cycle, team in marks:
            x = cycle / CYCLES_PER_SECOND / 60
            ax.axvline(x, color="grey", linestyle="--", linewidth=1)
            ax.annotate(f" {team}", (x, 0.01), xycoords=("data", "axes fraction"),
                        va="bottom", fontsize=8, color="grey")  # the legend is at the top
        ax.set_xlabel("simulated time (minutes)")
        ax.set_ylabel(f"goals per 100 s (windows of {window_s:g} s)")
        ax.set_title(f"goal rate, seed {summary.get('seed')}, {summary.get('mode')}: "
                     f"{score[0]} - {score[1]} after {summary.get('cycles', 0)} cycles")
        ax.set_xlim(minutes[0], minutes[-1])
        ax.set_ylim(0, 1.3 * max([*left, *right, 1.0]))  # headroom for the legend
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", ncols=2)
        fig.tight_layout()
        tmp = path.with_name(path.stem + ".tmp.png")
        fig.savefig(tmp)
        tmp.replace(path)
    finally:
        plt.close(fig)
    return path


# What a launch leaves in its run folder that another one would write over or delete.
_RUN_MARKS = ("children.json", "summary.json", "policy_player_*.yaml", "bag")


def check_run_dir(run_dir: Path) -> None:
    """ConfigError if ``run_dir`` is not a folder a launch may use: a file, or the folder
    of an earlier run (a new launch would write over its summary, logs and bag, and
    delete its learned policies, which a ``policy_in`` may be reading)."""
    if not run_dir.exists():
        return
    if not run_dir.is_dir():
        raise ConfigError(f"--run-dir {run_dir}: is a file, not a folder")
    found = [m for m in _RUN_MARKS if any(run_dir.glob(m))]
    if found:
        raise ConfigError(f"--run-dir {run_dir}: holds an earlier run ({', '.join(found)}), "
                          f"which this launch would write over: give a new folder (or "
                          f"none, for runs/<timestamp>/), or delete that one")


def default_run_dir() -> Path:
    return Path("runs") / datetime.now().strftime("%Y%m%d-%H%M%S-%f")


# --- CLI ------------------------------------------------------------------------------------
def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("launch", help="start a distributed match (referee, players, opponent)",
                       description="Start the referee, the player nodes and the opponent as "
                                   "child processes, show a live status line, and print the "
                                   "summary when the match is over.")
    p.add_argument("config", type=given_path, nargs="?", default=None,
                   help="match YAML (default: config/match.yaml)")
    p.add_argument("--players-per-process", type=int, choices=(1, 11), default=None,
                   help="1: a process per player; 11: all players in one process")
    p.add_argument("--run-dir", type=given_path, default=None,
                   help="folder for logs and parameters (default: runs/<timestamp>/)")
    p.add_argument("--seed", type=int, default=None, help="override the match seed")
    p.add_argument("--max-cycles", type=int, default=None, help="override max_cycles")
    p.add_argument("--home", default=None,
                   help="override the home team (e.g. psp: the learning team)")
    p.add_argument("--away", default=None, help="override the opponent team")
    p.add_argument("--quiet", action="store_true", help="no live status line")
    p.add_argument("--record", action=argparse.BooleanOptionalAction, default=None,
                   help="record the match's topics to RUN_DIR/bag (rosbag2, MCAP) from "
                        "cycle 0; --no-record: not, whatever the match YAML's record says")
    p.set_defaults(func=run_launch)

    s = sub.add_parser("swap-opponent", help="replace the running opponent node",
                       description="Ask the running launcher to stop the opponent node and "
                                   "start NAME in its place; the match goes on.")
    s.add_argument("name", help="team of the new opponent (e.g. opp_b)")
    s.add_argument("--timeout", type=float, default=20.0,
                   help="seconds to wait for the launcher (default 20)")
    s.set_defaults(func=run_swap)


def run_launch(args: argparse.Namespace) -> int:
    from psp_ros.config import config_dir

    path = args.config if args.config is not None else config_dir() / "match.yaml"
    if not path.exists() and not path.is_absolute() and (config_dir() / path).is_file():
        path = config_dir() / path  # demo.yaml is config/demo.yaml, as pools and specs
    cfg = load_match_config(path, players_per_process=args.players_per_process,
                            seed=args.seed, max_cycles=args.max_cycles, home=args.home,
                            away=args.away, record=args.record)
    try:
        check_config(cfg)
    except ConfigError as exc:  # the pool, policy or learner settings the file names
        raise ConfigError(f"{path}: {exc}") from None
    if args.run_dir is not None:
        check_run_dir(args.run_dir)
    launcher = Launcher(cfg, args.run_dir or default_run_dir(),
                        status_stream=None if args.quiet else sys.stderr)
    code, _ = launcher.run()
    return code


def world_state_publishers(node: Any) -> int:
    """How many publishers of /psp/world_state ``node`` sees (one per match): another
    match's referee, whatever its node name, or a bag replayed into this domain."""
    return node.count_publishers(topics.WORLD_STATE)


def another_match_text(env: dict[str, str], found: str) -> str:
    """The launcher's one line when another match holds its ROS domain."""
    from psp_ros.ros.transport import domain_shown

    return (f"error: another psp_ros match, or another publisher of the world state such "
            f"as a bag replay, is running in ROS_DOMAIN_ID {domain_shown(env)} ({found}): "
            f"stop it, or "
            f"give this match its own domain (ros_domain_id in the launch config, or "
            f"ROS_DOMAIN_ID)")


def unknown_team_text(name: str) -> str:
    """``unknown team 'x' (did you mean ...?); valid: ...``"""
    from psp_ros.config import did_you_mean
    from psp_ros.teams import team_names

    names = team_names()
    return f"unknown team {name!r}{did_you_mean(name, names)}; valid: {', '.join(names)}"


_SWAP_FIND_LAUNCHER_S = 8.0  # discovery of a running launcher, on a loaded machine


def run_swap(args: argparse.Namespace) -> int:
    import rclpy
    from rclpy.task import Future
    from std_msgs.msg import String

    from psp_ros.cli.topic import node_names
    from psp_ros.ros import qos, topics
    from psp_ros.ros.runtime import make_executor, spin_until

    if not math.isfinite(args.timeout) or args.timeout <= 0:
        raise ValueError("--timeout must be > 0")
    from psp_ros.teams import team_names

    if args.name not in team_names():  # the launcher checks too; say it without waiting
        raise ValueError(unknown_team_text(args.name))
    use_default_transport()
    context = rclpy.Context()
    rclpy.init(context=context)
    executor = make_executor(context=context)
    try:
        node = rclpy.create_node(f"psp_swap_{os.getpid()}", context=context)
        executor.add_node(node)
        answer: Future = Future()
        ready: Future = Future()
        sub = node.create_subscription(
            String, topics.SWAP_RESULT, lambda m: answer.done() or answer.set_result(m.data),
            qos.CONTROL_QOS)
        pub = node.create_publisher(String, topics.SWAP_REQUEST, qos.CONTROL_QOS)

        def check() -> None:
            # Both directions matched, so neither the request nor the answer is lost.
            matched = pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0
            if matched and not ready.done():
                ready.set_result(True)

        node.create_timer(0.05, check)
        deadline = time.monotonic() + args.timeout
        # No launcher node on the graph after discovery has had its time: no match, so
        # say so then rather than at the end of --timeout.
        waited = min(args.timeout, _SWAP_FIND_LAUNCHER_S)
        found = spin_until(executor, ready, waited)
        launcher = f"{topics.NAMESPACE}/{topics.LAUNCHER_NODE}"
        if not found and waited < args.timeout and launcher in node_names(node):
            waited = args.timeout  # a launcher is there: wait for its topics to match
            found = spin_until(executor, ready, max(0.0, deadline - time.monotonic()))
        if not found:
            from psp_ros.cli.topic import graph_advice

            print("psp-ros swap-opponent: error: no launcher found on "
                  f"{topics.SWAP_REQUEST} within {waited} s. {graph_advice()}",
                  file=sys.stderr)
            return 2
        pub.publish(String(data=args.name))
        if not spin_until(executor, answer, max(0.1, deadline - time.monotonic())):
            print("psp-ros swap-opponent: error: the launcher did not answer within "
                  f"{args.timeout} s", file=sys.stderr)
            return 1
        result = answer.result()
        if result.startswith("error: "):
            print(f"psp-ros swap-opponent: {result}", file=sys.stderr)
            return 2
        print(result)
        return 0 if result.startswith("ok") else 1
    finally:
        with contextlib.suppress(Exception):
            executor.shutdown()
        rclpy.try_shutdown(context=context)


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
        raise ConfigError(f"pool: no such plan pool {cfg.pool!r} (neither from the working "
                          "directory nor under config/)")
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
