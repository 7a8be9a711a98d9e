"""The launcher: starts the nodes of one match, supervises them, and stops them.

It starts the referee, the player processes (11, or one process hosting 11 nodes
with ``players_per_process: 11``) and the opponent as child processes, each leading
its own process group, with its stdout/stderr in ``RUN_DIR/NAME.log`` and its
parameters in a generated ``RUN_DIR/NAME.yaml`` (``--params-file``), written from the
node's parameter record (psp_ros.ros.node_params). Its monitor node
(psp_ros.launch.monitor) shows the live status line and answers swap requests; the
match ends when the referee reports TIME_OVER and exits, and psp_ros.launch.report
prints the end of it.

No orphans: the children arm PR_SET_PDEATHSIG (psp_ros.ros.runtime.die_with_parent),
so even a SIGKILLed launcher takes them down; a normal stop, Ctrl-C or SIGTERM sends
SIGINT, then SIGTERM, then SIGKILL to each child's process group after time-outs.

Swapping the opponent: ``psp-ros swap-opponent opp_b`` publishes the name on
``/psp/launcher/swap``; the launcher stops the running opponent, starts the new one
and answers on ``/psp/launcher/swap_result``. The referee's lockstep wait covers the
gap (each missed cycle counted).
"""

from __future__ import annotations

import atexit
import contextlib
import dataclasses
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import yaml

from psp_ros.launch.config import MatchLaunchConfig, away_teams, unknown_team_text
from psp_ros.launch.monitor import Monitor, another_match_before_start
from psp_ros.launch.processes import Child, exit_text, signal_group, stop_children
from psp_ros.launch.report import report_match, report_part
from psp_ros.ros import topics
from psp_ros.ros.node_params import NodeParams, OpponentParams, PlayerParams, RefereeParams
from psp_ros.ros.scheduling import SCHED_ENV
from psp_ros.ros.shm import SHM_DIR
from psp_ros.ros.topics import EXTERNAL
from psp_ros.ros.transport import use_default_transport


@dataclass
class Launcher:
    """Starts and supervises the nodes of one match; ``run()`` until TIME_OVER."""

    cfg: MatchLaunchConfig
    run_dir: Path
    out: TextIO = sys.stdout
    status_stream: TextIO | None = sys.stderr  # None: no status line
    json_line: bool = False  # end with the summary as one JSON line (--json)
    children: dict[str, Child] = field(default_factory=dict)
    opponents_started: int = 0
    shm_dir: Path = SHM_DIR  # where Fast DDS keeps its shared-memory files

    def __post_init__(self) -> None:
        self._made_run_dir = not self.run_dir.exists()
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.env = dict(os.environ)
        self.env["PSP_ROS_PARENT_PID"] = str(os.getpid())
        self.env["PYTHONUNBUFFERED"] = "1"
        self.env["PYTHONFAULTHANDLER"] = "1"  # a crash leaves its Python stack in the log
        use_default_transport(self.env, self.cfg.namespace)
        if self.cfg.ros_domain_id is not None:
            self.env["ROS_DOMAIN_ID"] = str(self.cfg.ros_domain_id)
        self.summary_path = self.run_dir / "summary.json"
        self.plot_path = self.run_dir / "goal_rate.png"
        self._retired: list[Child] = []
        self.started_at = time.monotonic()  # when start() started the nodes
        self._stop_signal: int | None = None
        # (the referee's last reported cycle when asked, new team) of every swap
        self.swaps: list[tuple[int | None, str]] = []

    # --- what each node is given ------------------------------------------------------
    def _learning_file(self) -> str:
        """The learner YAML the players load ("" for config/learning.yaml)."""
        data = self.cfg.learner_settings()
        if data is None:
            return ""
        path = self.run_dir / "learning.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return str(path.resolve())

    def _sim_config(self) -> str:
        sim = self.cfg.sim_config
        return str(Path(sim).resolve()) if sim else ""

    def referee_params(self, recorder: str = "") -> RefereeParams:
        """The referee's parameters; ``recorder``: the recorder node it waits for."""
        c = self.cfg
        return RefereeParams(
            seed=c.seed, sim_config=self._sim_config(), mode=c.mode,
            max_cycles=c.max_cycles, lockstep_timeout=c.lockstep_timeout,
            startup_timeout=c.startup_timeout, cycle_period=c.cycle_period,
            left_unums=list(c.players), expect_opponent=c.opponent,
            opponent_node="" if self.external else topics.OPPONENT_NODE,
            summary_path=str(self.summary_path), wait_for_recorder=recorder,
            **self._checkpoints("referee"))

    @property
    def checkpoint_dir(self) -> Path:
        return self.run_dir / "checkpoints"

    def _checkpoints(self, folder: str) -> dict[str, Any]:
        """The checkpoint parameters of a node whose checkpoints go in ``folder`` (under
        RUN_DIR/checkpoints), or none without ``checkpoint_every``."""
        every = self.cfg.checkpoint_every
        if not every:
            return {}
        return {"checkpoint_dir": str((self.checkpoint_dir / folder).resolve()),
                "checkpoint_every": every}

    def player_params(self) -> PlayerParams:
        """The players' parameters, but the default unum (writes RUN_DIR/learning.yaml
        when the match has learner settings)."""
        c = self.cfg
        return PlayerParams(
            team=c.home, seed=c.seed, sim_config=self._sim_config(),
            pool=str(Path(c.pool).resolve()) if c.pool else "",
            learning=self._learning_file(),
            policy_in=str(Path(c.policy_in).resolve()) if c.policy_in else "",
            reset_trace=c.reset_trace, final_status_dir=str(self.run_dir.resolve()),
            **self._checkpoints("players"))

    def opponent_params(self, team: str, name: str = "opponent") -> OpponentParams:
        """The parameters of opponent child ``name``: each started opponent (a swap starts
        a new one) keeps checkpoints of its own, so only a restart of that one resumes."""
        return OpponentParams(team=team, seed=self.cfg.seed, sim_config=self._sim_config(),
                              **self._checkpoints(name))

    # --- processes ------------------------------------------------------------------
    def _params_file(self, name: str, params: NodeParams, omit: Sequence[str]) -> Path:
        path = self.run_dir / f"{name}.yaml"
        path.write_text(yaml.safe_dump({"/**": {"ros__parameters": params.as_params(omit)}},
                                       sort_keys=False))
        return path

    def spawn(self, name: str, module: str, params: NodeParams,
              extra: list[str] | None = None, omit: Sequence[str] = ()) -> Child:
        """Start node process ``name`` (``python -m module``) with ``params`` (but the
        ``omit`` ones, which ``extra`` arguments set) in its params file."""
        params_file = self._params_file(name, params, omit)
        log_path = self.run_dir / f"{name}.log"
        cmd = [sys.executable, "-m", module, *(extra or []), "--ros-args", "--params-file",
               str(params_file), *self.remaps(name)]
        child = Child(name, self._popen(name, cmd, log_path, "wb"), log_path, cmd)
        self.children[name] = child
        self._write_children()
        return child

    def remaps(self, name: str) -> list[str]:
        """The ROS remaps of node process ``name``: into the match's namespace, and for
        the referee of a match outside the default one its clock, which would otherwise
        go out on the ``/clock`` every match shares (topics.clock_topic)."""
        ns = self.cfg.namespace
        out = ["-r", f"__ns:={ns}"]
        if name == "referee" and topics.clock_topic(ns) != topics.CLOCK:
            out += ["-r", f"{topics.CLOCK}:={topics.clock_topic(ns)}"]
        return out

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
        if child.name == "referee":
            if not self.cfg.checkpoint_every:
                return False  # a new referee would start the match again from cycle 0
            if "resume:=true" not in child.command:  # from its latest checkpoint
                child.command = [*child.command, "-p", "resume:=true"]
        self._retired.append(Child(child.name, child.proc, child.log_path, child.command,
                                   reported=True))
        with child.log_path.open("ab") as log:
            log.write(f"\n--- respawned after exit code {child.proc.returncode} ---\n".encode())
        child.proc = self._popen(child.name, child.command, child.log_path, "ab")
        child.started_at = time.monotonic()
        child.respawns += 1
        child.reported = False
        self._write_children()
        return True

    def child_of_node(self, node: str) -> Child | None:
        """The running child process that hosts node ``node`` (``player_3``, ``opponent``),
        or None."""
        if node.startswith("player_"):
            return self.children.get(node) or self.children.get("players")
        if node == "opponent":
            opponents = [c for n, c in self.children.items() if n.startswith("opponent")]
            return opponents[-1] if opponents else None
        return self.children.get(node)

    def _write_children(self) -> None:
        data = {c.name: c.pid for c in [*self._retired, *self.children.values()]}
        tmp = self.run_dir / "children.json.tmp"
        tmp.write_text(json.dumps({"launcher": os.getpid(), "children": data}))
        tmp.replace(self.run_dir / "children.json")

    def start(self) -> None:
        """Start every node this launcher runs (``nodes``): referee first (it waits for
        the others before kick-off); with ``record``, the recorder before it."""
        c = self.cfg
        self.started_at = time.monotonic()
        self.summary_path.unlink(missing_ok=True)
        if c.runs("referee"):
            # The referee waits for this recorder (its node is named after its pid), not
            # for any other one that may run beside the match.
            recorder = topics.recorder_node(self.start_recorder().pid) if c.record else ""
            self.spawn("referee", "psp_ros.ros.referee_node", self.referee_params(recorder))
        if c.runs("players"):
            self.start_players()
        if c.opponent and c.runs("opponent") and not self.external:
            self.start_opponent(c.away)

    def start_players(self) -> None:
        c = self.cfg
        for pattern in ("final_status_player_*.json", "policy_player_*.yaml"):
            for old in self.run_dir.glob(pattern):
                old.unlink()
        player = self.player_params()
        if c.players_per_process == 11:
            if c.players:  # --unums gives each node its unum
                self.spawn("players", "psp_ros.ros.players_node", player,
                           ["--unums", ",".join(str(u) for u in c.players)], omit=("unum",))
        else:
            for u in c.players:
                self.spawn(f"player_{u}", "psp_ros.ros.player_node",
                           dataclasses.replace(player, unum=u), ["--unum", str(u)])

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
               str(self.bag_path), "--namespace", self.cfg.namespace]
        child = Child("recorder", self._popen("recorder", cmd, log_path, "wb"), log_path, cmd)
        self.children["recorder"] = child
        self._write_children()
        return child

    def start_opponent(self, team: str) -> Child:
        self.opponents_started += 1
        name = "opponent" if self.opponents_started == 1 else \
            f"opponent_{self.opponents_started}"
        return self.spawn(name, "psp_ros.ros.opponent_node", self.opponent_params(team, name))

    @property
    def external(self) -> bool:
        """Whether the opponent now is an external node (``away``/a swap: external)."""
        return self.opponent_now == EXTERNAL

    @property
    def opponent_now(self) -> str:
        """The opponent team playing now: ``away``, or the last swap's."""
        return self.swaps[-1][1] if self.swaps else self.cfg.away

    def external_example(self) -> str:
        """How to start the example opponent into this match (its namespace given)."""
        ns = self.cfg.namespace
        return "python examples/opponent_node.py" + (
            "" if ns == topics.NAMESPACE else f" --ros-args -r __ns:={ns}")

    def swap_opponent(self, team: str, at_cycle: int | None = None) -> str:
        """Stop the running opponent, start ``team`` in its place (for ``external``,
        none: the user's node plays); a one-line result. The referee is told whose
        commands count now (``topics.OPPONENT_EXPECTED``) by the caller.

        ``at_cycle``: the match's cycle as last reported when the swap was asked for
        (the goal-rate plot marks the swap at the opponent's gap that follows it)."""
        if team not in away_teams():
            return f"error: {unknown_team_text(team, away=True)}"
        old = [n for n in self.children if n.startswith("opponent")]
        for name in old:
            child = self.children.pop(name)
            self._retired.append(child)
            stop_children([child], sigint_timeout=3.0, sigterm_timeout=2.0)
        self.swaps.append((at_cycle, team))
        when = "" if at_cycle is None else \
            f" (asked at cycle {at_cycle}; it plays from the first cycle it answers)"
        if team == EXTERNAL:
            self.say(f"opponent swapped{when}: external (the referee takes "
                     f"{topics.qualified(topics.RIGHT_COMMAND, self.cfg.namespace)} from the "
                     f"first node that publishes it: start yours, e.g. "
                     f"{self.external_example()})")
        else:
            new = self.start_opponent(team)
            self.say(f"opponent swapped{when}: {team} (pid {new.pid}, log "
                     f"{new.log_path.name})")
        return f"ok {team}"

    def stop(self) -> None:
        """Stop every node, the recorder last (it records until the others have gone)."""
        nodes = [c for c in [*self.children.values(), *self._retired] if c.name != "recorder"]
        stop_children(nodes, self.cfg.sigint_timeout, self.cfg.sigterm_timeout)
        recorder = self.children.get("recorder")
        if recorder is not None:
            stop_children([recorder], self.cfg.sigint_timeout, self.cfg.sigterm_timeout)

    def remove_shm_leftovers(self, before: bool = False) -> None:
        """Remove the Fast DDS shared-memory files that no live process holds (psp_ros.ros.shm)
        and say how many, and whose: ``before`` the nodes start, of processes that ended
        earlier; at the end, of this match's nodes that did not close their participant
        (``unclean_exits``), or else of processes outside the match. The files name no
        process, so that is as much as can be told; a normal exit leaves none."""
        from psp_ros.ros.shm import remove_leftovers

        removed = remove_leftovers(self.shm_dir)
        if not removed:
            return
        where = f"shared memory: removed {removed} files in {self.shm_dir}"
        if before:
            self.say(f"{where} that processes which ended before this match had left (killed "
                     f"or crashed, without closing their DDS participant)")
            return
        unclean = self.unclean_exits()
        if unclean:
            self.say(f"{where} that processes which died during the match had left; of this "
                     f"match's nodes, {', '.join(unclean)}")
        else:
            self.say(f"{where} that processes outside this match left during it (killed or "
                     f"crashed, without closing their DDS participant: a psp-ros command "
                     f"stopped with kill -9, say); every node of this match closed its own")

    def unclean_exits(self) -> list[str]:
        """This match's node processes, restarted ones too, that ended without closing their
        DDS participant (so may have left shared-memory files): killed by a signal (a crash,
        the stop's SIGKILL), ended at once on a second signal, or with their middleware's
        teardown cut short (``teardown_guard``); "player_3 (was killed by SIGKILL)"."""
        from psp_ros.ros.runtime import TEARDOWN_CUT

        found = []
        for child in [*self._retired, *self.children.values()]:
            code = child.proc.poll()
            if code is None:
                continue
            if code < 0 or 128 < code < 160:
                how = exit_text(code, child.log_path) if code < 0 else \
                    f"ended at once with code {code}"
            elif _log_says(child.log_path, TEARDOWN_CUT, "\nTimeout ("):  # (faulthandler's)
                how = "its middleware's teardown was cut short"
            else:
                continue
            found.append(f"{child.name} ({how})")
        return found

    def theta_note(self) -> str | None:
        """A note when the players' learners cannot update theta in this match: too few
        cycles for update_every, counting their steps as they do (a legacy policy's
        ``policy_in`` steps first; psp_ros.learning.config.theta_stays_note)."""
        from psp_ros.config import config_dir
        from psp_ros.learning import load_learner_config
        from psp_ros.learning.checkpoint import saved_steps
        from psp_ros.learning.config import theta_stays_note

        c = self.cfg
        if c.home != "psp" or not c.max_cycles or not c.runs("players"):
            return None
        settings = c.learner_settings()
        learner = load_learner_config(config_dir() / "learning.yaml" if settings is None
                                      else settings)
        before = saved_steps(c.policy_in) if c.policy_in else 0
        return theta_stays_note(learner, c.max_cycles, before)

    def _kill_all(self) -> None:
        for c in [*self.children.values(), *self._retired]:
            signal_group(c, signal.SIGKILL)

    # --- run -------------------------------------------------------------------------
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
        use_default_transport(namespace=self.cfg.namespace)  # as its children
        context = rclpy.Context()
        rclpy.init(context=context, domain_id=self.cfg.ros_domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        monitor = None
        try:
            # (Without the referee here, the match's own referee may already be up.)
            if self.cfg.runs("referee") and another_match_before_start(self, context):
                if self._made_run_dir:  # nothing was started: leave no empty run folder
                    with contextlib.suppress(OSError):
                        self.run_dir.rmdir()
                return 1, None
            self.remove_shm_leftovers(before=True)
            note = self.theta_note()
            if note:
                self.say(f"note: {note}")
            self.start()
            self.say(f"run folder: {self.run_dir}  ({len(self.children)} processes)")
            monitor = Monitor(self, context)
            code = monitor.spin()
            monitor.destroy()
            monitor = None
            self.stop()  # a referee stopped early writes its summary as it exits
            self.remove_shm_leftovers()
            if not self.cfg.runs("referee"):  # its summary is the referee's host's
                return report_part(self, code), None
            summary = self.read_summary()
            if summary is not None:
                code = report_match(self, summary, code)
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

    def read_summary(self) -> dict[str, Any] | None:
        try:
            return json.loads(self.summary_path.read_text())
        except (OSError, ValueError):
            return None

    @property
    def learns(self) -> bool:
        """Whether the home players learn (psp): random-plans has a status, no theta."""
        return self.cfg.home == "psp"

    # --- output ----------------------------------------------------------------------
    _status_shown = False
    _board: Any = None  # the monitor's StatusBoard of the players' PlanStatus

    def say(self, text: str) -> None:
        self._clear_status()
        print(text, file=self.out, flush=True)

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


def _log_says(log_path: Path, *words: str) -> bool:
    """Whether a node's log holds one of ``words``."""
    try:
        text = log_path.read_text(errors="replace")
    except OSError:
        return False
    return any(w in text for w in words)
