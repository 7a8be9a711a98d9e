"""The referee node: owns the ``Referee``, publishes every cycle, collects the commands.

    python -m psp_ros.ros.referee_node --ros-args -p seed:=1 -p max_cycles:=3000

Lockstep mode (default): publish cycle t, hold the first valid command of cycle t
from every controlled player and the opponent, then step at once. The wait is
bounded by ``lockstep_timeout`` (like rcssserver's synch mode): a player that has
not answered by then gets a no-op for that cycle and a miss is counted. Before the
kick-off the referee republishes cycle 0 until every controlled node has answered
once (or ``startup_timeout`` passes), so nodes that start late miss nothing.
During the match, a cycle still open after ``_REPUBLISH_S`` is published again, so a
node that was restarted (or lost a message) answers it within ``lockstep_timeout``
and the match is the same as if nothing had happened; the nodes that had answered
repeat their answer. Those repeats (of a republished cycle, before or after it
closed) are expected and counted apart, as ``repeats``; ``dropped`` counts only what
should not have been sent.
Real-time mode: one step every ``cycle_period`` seconds on a wall-clock timer.

History and checkpoints (psp_ros.ros.checkpoints): the referee keeps the world states
it published since the checkpoint before last and serves them on
``/psp/referee/history`` (psp_ros_msgs/History), so a restarted node catches up by
itself. With ``checkpoint_dir`` it saves the match every ``checkpoint_every`` cycles;
``resume`` starts from the latest of them.

Commands are checked here only for where they come from (side, uniform number,
topic, cycle, duplicates): anything else is dropped and counted. Values (NaN, inf,
power out of range, unknown kinds) go through the Referee's own sanitise, which
rejects or clamps and counts them, exactly as in a headless match.
"""

from __future__ import annotations

if __name__ == "__main__":  # before the imports below: a stop while they run is quiet
    from psp_ros.ros.boot import quiet_early_stops

    quiet_early_stops()

import dataclasses
import json
import os
import pickle
import sys
import time
from collections import deque
from functools import partial
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from psp_ros_msgs.msg import PlayerCommand, TeamCommand
from psp_ros_msgs.msg import WorldState as WorldStateMsg
from psp_ros_msgs.srv import History
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from psp_ros.ros import qos, topics
from psp_ros.ros.checkpoints import CheckpointError, CheckpointStore, crash_due, due
from psp_ros.ros.codec import (
    WorldStateEncoder,
    clock_to_serialized,
    player_command_from_serialized,
    sim_time,
    team_command_from_serialized,
)
from psp_ros.ros.lockstep import OPPONENT, Lockstep, Receipt, Tick
from psp_ros.ros.markers import MatchMarkers
from psp_ros.ros.node_params import (
    LOCKSTEP,
    NodeConfigError,
    RefereeParams,
    params_help,
)
from psp_ros.ros.params import declare_record
from psp_ros.ros.recorder import parse_startup, startup_needs
from psp_ros.ros.runtime import (
    PspNode,
    node_parser,
    publisher_names,
    run_node_program,
    subscribe_with_sender,
)
from psp_ros.ros.senders import Sender, SenderBinding, node_fqn
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.referee import PHYSICS_STREAM, Referee, load_kernels, match_streams
from psp_ros.sim.state import UNUMS, WorldState
from psp_ros.sim.summary import summary_record

_TICK_S = 0.25  # before kick-off: republish cycle 0 this often
_REPUBLISH_S = 0.5  # in the match: an open lockstep cycle older than this is published again
_MALFORMED_LOG_S = 5.0  # a stream of undecodable commands is logged once per this period
_BAD_COMMAND_LOG_S = 5.0  # so are dropped, rejected and clamped commands
_HISTORY_MARGIN = 100  # cycles of history kept beyond two checkpoint periods

PARAMS = RefereeParams.specs()  # names, defaults, ranges: psp_ros.ros.node_params


def match_config(path: str, max_cycles: int) -> SimConfig:
    """The sim config with the match length set to ``max_cycles`` (0: keep the file's)."""
    cfg = load_sim_config(path or None)
    if max_cycles > 0:
        limit = cfg.rules.match_cycles
        limit = max_cycles if limit == 0 else min(limit, max_cycles)
        cfg = dataclasses.replace(cfg, rules=dataclasses.replace(cfg.rules, match_cycles=limit))
    return cfg


def output_file_problem(path: str) -> str | None:
    """Why a file could not be written at ``path`` at the end of the match (None: it can,
    or no path was given)."""
    if not path:
        return None
    target = Path(path)
    if target.is_dir():
        return f"{path!r} is a folder, not a file"
    if not target.parent.is_dir():
        return f"no such folder {str(target.parent)!r} (create it first)"
    return None


def foreign_text(foreign: list[dict[str, Any]]) -> str:
    """``/psp/stray on /psp/left/player_3/command; ...``: the foreign publishers (their
    messages are counted in ``dropped_foreign``)."""
    return "; ".join(f"{f['node']} on {f['topic']}" for f in foreign)


def silent_text(silent: dict[str, float]) -> str:
    """``player_3 12.5 s; opponent 12.5 s``: the nodes the open cycle waits for."""
    return "; ".join(f"{name} {seconds:g} s" for name, seconds in silent.items())


class RefereeNode(PspNode):
    """Translate commands in, step the Referee, publish the world state, the clock, stats."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(topics.REFEREE_NODE, **kwargs)
        p = declare_record(self, RefereeParams)
        self.p = p
        problem = output_file_problem(p.summary_path)
        if problem:  # found now, not when the match is over and its summary is due
            raise NodeConfigError(f"parameter summary_path: {problem}")
        config = match_config(p.sim_config, p.max_cycles)
        load_kernels(config)  # before kick-off, not in the first (timed) cycle
        self.referee = Referee(config, match_streams(p.seed)[PHYSICS_STREAM])
        self.checkpoints = CheckpointStore(p.checkpoint_dir, self.get_name(),
                                           self.fingerprint()) if p.checkpoint_dir else None
        if p.resume and self.checkpoints is None:
            raise NodeConfigError("parameter resume: needs a checkpoint_dir to resume from")
        self.lockstep = p.mode == LOCKSTEP
        self._expect_right = bool(p.expect_opponent)
        # The protocol: when to step, what to republish, what is a miss, a drop, a repeat.
        self.protocol = Lockstep(p.left_unums, self._expect_right,
                                 timeout=p.lockstep_timeout, republish_after=_REPUBLISH_S,
                                 startup_timeout=p.startup_timeout, now=time.monotonic(),
                                 lockstep=self.lockstep)
        self.history_served = 0
        self._silent_said: dict[str, int] = {}
        self._last_published = b""
        self._bad_seen = (0, 0)  # physics stats (rejected, clamped) last looked at
        self._said_at: dict[str, float] = {}  # kind of bad command: when last logged
        self._started_at: float | None = None
        self._started_cycle = 0
        self._ended_at: float | None = None
        self._summary_done = False
        self.resumed_from: int | None = None
        if p.resume:
            self._resume()
        # Every world state published since the checkpoint before last (CDR bytes, by
        # cycle): a restarted node's catch-up needs those from its own last checkpoint.
        self._history: deque[tuple[int, bytes]] = deque(
            maxlen=2 * p.checkpoint_every + _HISTORY_MARGIN)
        self.create_service(History, topics.HISTORY_SERVICE, self._on_history)

        self._state = self.referee.state()
        self._encoder = WorldStateEncoder()  # the world state goes out as ready CDR bytes
        self._pub_state = self.create_publisher(WorldStateMsg, topics.WORLD_STATE,
                                                qos.WORLD_STATE_PUB_QOS)
        self._pub_clock = self.create_publisher(Clock, topics.CLOCK, qos.CLOCK_QOS)
        self._pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS,
                                               qos.DIAGNOSTICS_QOS)
        # Commands arrive raw (CDR bytes) and are decoded with struct: rclpy would build
        # a message object (12 nested ones for a TeamCommand) per command.
        # Each command topic listens to one publisher: the node the match expects there.
        # (Bindings and log lines name topics in full: /m2/right/command in a match
        # under /m2.)
        ns = self.get_namespace()
        self._command_topics = ("", *(self.resolve_topic_name(topics.player_command(u))
                                      for u in UNUMS))
        self._right_topic = self.resolve_topic_name(topics.RIGHT_COMMAND)
        self._bindings = {u: SenderBinding(self._command_topics[u],
                                           node_fqn(ns, topics.player_node(u)))
                          for u in UNUMS}
        self._bindings[OPPONENT] = SenderBinding(
            self._right_topic, node_fqn(ns, p.opponent_node) if p.opponent_node else None)
        self.create_subscription(String, topics.OPPONENT_EXPECTED, self._on_opponent_expected,
                                 qos.OPPONENT_EXPECTED_QOS)
        self._names = publisher_names(self)
        for unum in UNUMS:
            subscribe_with_sender(self, PlayerCommand, topics.player_command(unum),
                                  partial(self._on_player_command, unum), qos.COMMAND_QOS)
        subscribe_with_sender(self, TeamCommand, topics.RIGHT_COMMAND, self._on_team_command,
                              qos.COMMAND_QOS)
        self.create_wall_timer(p.diagnostics_period, self._publish_diagnostics)
        self._markers: MatchMarkers | None = None
        if p.markers_period > 0:
            self._markers = MatchMarkers(config)
            self._pub_markers = self.create_publisher(MarkerArray, topics.MARKERS,
                                                      qos.MARKERS_QOS)
            self.create_wall_timer(p.markers_period, self._publish_markers)
        self.create_wall_timer(_TICK_S, self._on_tick)
        self._step_timer = self.create_wall_timer(
            p.lockstep_timeout if self.lockstep else p.cycle_period, self._on_step_timer)
        self._step_timer.cancel()
        self._recorder_has: set[str] | None = None
        if p.wait_for_recorder:
            self.create_subscription(String, topics.RECORDER_STARTUP,
                                     self._on_recorder_startup, qos.CONTROL_QOS)
        self._next_publishers_warning = 0.0
        self._open_cycle()
        self.get_logger().info(
            f"{p.mode} match, seed {p.seed}, max_cycles {p.max_cycles}, "
            f"players {sorted(p.left_unums)}, opponent {self._expect_right}")

    # --- the cycle --------------------------------------------------------------------
    def _open_cycle(self) -> None:
        """Publish the current state and start waiting for its commands."""
        cycle = self._state.cycle
        if self.checkpoints is not None and due(cycle, self.p.checkpoint_every) \
                and cycle != self.resumed_from:
            self._save_checkpoint()
        crash = None if self.checkpoints is None else \
            crash_due(self.checkpoints.name, cycle, self.checkpoints.folder)
        if crash is not None:
            os.kill(os.getpid(), crash)  # a test's crash or hang (checkpoints.CRASH_ENV)
        self.protocol.open(cycle, time.monotonic())
        self._publish_state(self._state)
        history = self._history
        if not history or history[-1][0] < cycle:
            history.append((cycle, self._last_published))
        if self.lockstep and not self.protocol.starting:
            self._step_timer.reset()
            if self.protocol.due:
                self._advance()

    def _advance(self) -> None:
        """Step the Referee with the held commands; a missing node gets a no-op, counted."""
        if not self.protocol.waiting:
            return
        commands = self.protocol.close()
        if self._started_at is None:
            self._started_at = time.perf_counter()
            self._started_cycle = self.referee.cycle
        self._state = self.referee.step(commands)
        stats = self.referee.physics.stats
        if stats.rejected != self._bad_seen[0] or stats.clamped != self._bad_seen[1]:
            self._say_sanitised(stats.rejected, stats.clamped)
        if self.referee.finished:
            self._ended_at = time.perf_counter()
            self._publish_state(self._state)
            self._end_match()
            return
        self._open_cycle()

    def _say_sanitised(self, rejected: int, clamped: int) -> None:
        """Log commands the step rejected or clamped (each kind as _drop does)."""
        news = [k for k, n, seen in (("rejected", rejected, self._bad_seen[0]),
                                     ("clamped", clamped, self._bad_seen[1])) if n != seen]
        self._bad_seen = (rejected, clamped)
        due = [k for k in news if self._time_to_say(k)]  # each kind's own clock
        if due:
            self.get_logger().warning(
                f"cycle {self._state.cycle - 1}: a command with a NaN or infinite value or "
                f"an unknown kind is rejected (a no-op), an out-of-range power or angle "
                f"clamped; so far {rejected} rejected, {clamped} clamped")

    def _publish_markers(self) -> None:
        """The current state as markers, if anyone watches: building and sending them
        costs about 0.8 ms (rclpy serialises the 28 nested markers), counting the
        subscribers microseconds, so a match nobody watches does not pay for them."""
        if self._pub_markers.get_subscription_count() > 0:
            self._pub_markers.publish(self._markers.of(self._state))

    def _on_step_timer(self) -> None:
        if not self.lockstep:
            self._advance()
        elif self.protocol.deadline(time.monotonic()):
            # (A timer event queued before the last reset is stale: the check skips it.)
            self._advance()

    def _on_tick(self) -> None:
        """Republish the open cycle for nodes that joined (or restarted) since."""
        action = self.protocol.tick(time.monotonic(), ready=self._recorder_ready())
        if action is Tick.REPUBLISH:
            self._publish_state(self._state)
        elif action is Tick.KICK_OFF:
            if self.protocol.missing:
                self.get_logger().warning(
                    f"kick-off without {', '.join(self.protocol.missing_names())} after "
                    f"{self.p.startup_timeout} s")
            if not self._recorder_ready():
                self.get_logger().warning(
                    f"kick-off without the recorder after {self.p.startup_timeout} s: "
                    f"it records from when it joins")
            self._kick_off()

    def _recorder_ready(self) -> bool:
        """With wait_for_recorder: whether the recorder has said it holds cycle 0's world
        state and the cycle-0 command of every node this referee waits for. (That the
        recorder's reader shows on the graph is not enough: in a loaded CI run it
        then still missed the first 68 cycles, its side of the match not made yet.)"""
        if not self.p.wait_for_recorder:
            return True
        if self._recorder_has is None:
            return False  # not heard from the recorder (a recorder by hand does not count)
        # What the nodes that answered sent (at kick-off that is every node, unless
        # startup_timeout ran out; then a node that never answered is its own warning).
        protocol = self.protocol
        return startup_needs(protocol.answered_unums(),
                             self._expect_right and protocol.held_right) \
            <= self._recorder_has

    def _on_recorder_startup(self, msg: Any) -> None:
        name, has = parse_startup(msg.data)
        if self.p.wait_for_recorder not in ("any", name):
            return  # another recorder, e.g. one started by hand beside this match
        if self._recorder_has is None:
            self.get_logger().info(f"recorder {name} is listening")
        self._recorder_has = has

    def _kick_off(self) -> None:
        everyone = not self.protocol.missing
        self.protocol.kick_off()
        if everyone:
            self.get_logger().info("all nodes answered: kick-off")
        if self.lockstep:
            self._advance()
        else:
            self._step_timer.reset()

    # --- receiving ------------------------------------------------------------------------
    def _malformed(self, topic: str, exc: ValueError) -> None:
        self.protocol.malformed()
        self.get_logger().warning(f"undecodable message on {topic} dropped: {exc}",
                                  throttle_duration_sec=_MALFORMED_LOG_S)

    def _from_the_match(self, key: int, gid: bytes) -> bool:
        """Whether a command of publisher ``gid``, not the bound one (the callbacks compare
        that first), on topic ``key`` (a uniform number, or OPPONENT) is the match's
        node's; a foreign one is counted and named."""
        binding = self._bindings[key]
        protocol = self.protocol
        verdict = binding.judge(gid, self._names.name(binding.topic, gid),
                                stalled=protocol.stalled(key), answered=protocol.answered(key))
        if verdict is Sender.BOUND:
            if binding.binds > 1:
                self.get_logger().info(f"{binding.topic}: now from {binding.bound_name} "
                                       f"(a new publisher of the node, which had stalled)")
            return True
        if verdict is Sender.FOREIGN:
            protocol.foreign()
            for name in binding.new_foreign():
                self.get_logger().error(
                    f"{name} publishes on {binding.topic} and is not this match's "
                    f"{binding.expected}: its commands are ignored")
            self._say_drop("foreign", binding.topic)
        return False

    def _on_opponent_expected(self, msg: Any) -> None:
        """The launcher swapped the opponent: from now on whose commands count."""
        name = msg.data.strip()
        binding = self._bindings[OPPONENT]
        expected = node_fqn(self.get_namespace(), name) if name else None
        if expected != binding.expected:
            binding.expect(expected)
            self.get_logger().info(f"{self._right_topic}: now from "
                                   f"{expected or 'the first node that publishes it'}")

    def foreign_publishers(self) -> list[dict[str, Any]]:
        """Every foreign publisher heard, by topic and node, with its samples ignored."""
        return [{"topic": b.topic, "node": name, "samples": n}
                for b in self._bindings.values() for name, n in sorted(b.foreign.items())]

    def _on_player_command(self, unum: int, data: bytes, gid: bytes) -> None:
        if gid != self._bindings[unum].bound and not self._from_the_match(unum, gid):
            return
        try:
            cycle, side, msg_unum, kind, power, direction = player_command_from_serialized(data)
        except ValueError as exc:
            self._malformed(self._command_topics[unum], exc)
            return
        self._received(self.protocol.player_command(unum, side, msg_unum, cycle, kind, power,
                                                    direction), self._command_topics[unum])

    def _on_team_command(self, data: bytes, gid: bytes) -> None:
        if gid != self._bindings[OPPONENT].bound and not self._from_the_match(OPPONENT, gid):
            return
        try:
            cycle, side, commands = team_command_from_serialized(data)
        except ValueError as exc:
            self._malformed(self._right_topic, exc)
            return
        self._received(self.protocol.team_command(side, cycle, commands),
                       self._right_topic)

    def _received(self, receipt: Receipt, topic: str) -> None:
        if receipt is Receipt.ACCEPTED:
            if self.protocol.complete and self.lockstep:
                if not self.protocol.starting:
                    self._advance()
                elif self._recorder_ready():
                    self._kick_off()  # else at a tick, once the recorder has cycle 0
        elif receipt is Receipt.DROPPED:
            self._say_drop(self.protocol.last_drop, topic)

    def _say_drop(self, key: str, topic: str) -> None:
        """Say that a command was dropped for reason ``key`` (every kind counted so far,
        at most once per _BAD_COMMAND_LOG_S: a flood does not flood the log)."""
        if self._time_to_say(key):
            counts = ", ".join(f"{k} {n}" for k, n in self.protocol.dropped.items() if n)
            self.get_logger().warning(
                f"command on {topic} dropped ({key}); dropped so far: {counts}")

    def _time_to_say(self, kind: str) -> bool:
        """Whether a bad command of ``kind`` is to be logged now: the first of its kind at
        once, then at most one per _BAD_COMMAND_LOG_S (each line gives the counts)."""
        now = time.monotonic()
        last = self._said_at.get(kind)
        if last is not None and now - last < _BAD_COMMAND_LOG_S:
            return False
        self._said_at[kind] = now
        return True

    # --- publishing -------------------------------------------------------------------------
    def _publish_state(self, state: WorldState) -> None:
        # Ready CDR bytes: the same message as world_state_to_msg would give (tested),
        # without building 24 Python message objects and converting them to C.
        self._last_published = self._encoder.encode(state)
        self._pub_state.publish(self._last_published)
        self._pub_clock.publish(clock_to_serialized(state.cycle))

    def counters(self) -> dict[str, Any]:
        return {**self.protocol.counters(), "foreign_publishers": self.foreign_publishers()}

    # --- history and checkpoints ------------------------------------------------------------
    def fingerprint(self) -> str:
        """What this referee's checkpoints must have been saved with."""
        p = self.p
        return (f"referee seed {p.seed} sim {p.sim_config!r} mode {p.mode} max_cycles "
                f"{p.max_cycles} players {sorted(p.left_unums)} opponent {p.expect_opponent}")

    def _save_checkpoint(self) -> None:
        data = pickle.dumps({"referee": self.referee, "counters": self.protocol.saved_counters()},
                            protocol=pickle.HIGHEST_PROTOCOL)
        self.checkpoints.save(self._state.cycle, data)

    def _resume(self) -> None:
        try:
            checkpoint = self.checkpoints.latest()
        except CheckpointError as exc:
            raise NodeConfigError(f"parameter resume: {exc}") from None
        if checkpoint is None:
            self.get_logger().warning(f"resume: no checkpoint in {self.p.checkpoint_dir}; the "
                                      f"match starts from cycle 0")
            return
        saved = pickle.loads(checkpoint.payload)  # this referee's own file
        self.referee = saved["referee"]
        self.protocol.restore_counters(saved["counters"])
        self._state = self.referee.state()
        self.resumed_from = checkpoint.cycle
        self.get_logger().warning(f"resumed from the checkpoint of cycle {checkpoint.cycle} "
                                  f"({checkpoint.path}): every node goes back there")

    def _on_history(self, request: Any, response: Any) -> Any:
        """The world states of cycles first..last as published (the History service)."""
        from rclpy.serialization import deserialize_message

        history = self._history
        oldest = history[0][0] if history else self._state.cycle
        newest = history[-1][0] if history else -1
        first, last = int(request.first_cycle), int(request.last_cycle)
        response.oldest_cycle = oldest
        if first > last or first < oldest or last > newest:
            response.ok = False
            response.message = (f"holds cycles {oldest}..{newest}, not {first}..{last}"
                                if history else "holds no cycle yet")
            return response
        start = first - oldest
        response.states = [deserialize_message(history[i][1], WorldStateMsg)
                           for i in range(start, start + last - first + 1)]
        response.ok = True
        self.history_served += 1
        self.get_logger().info(f"history: cycles {first}..{last} for a node catching up")
        return response

    def _rate(self) -> tuple[float, float]:
        if self._started_at is None:
            return 0.0, 0.0
        end = self._ended_at or time.perf_counter()
        wall = end - self._started_at
        cycles = self.referee.cycle - self._started_cycle
        return wall, (cycles / wall if wall > 0 else 0.0)

    def summary(self) -> dict[str, Any]:
        wall, _ = self._rate()
        extra: dict[str, Any] = {"history_served": self.history_served}
        if self.resumed_from is not None:
            extra["resumed_from"] = self.resumed_from
        return summary_record(self.referee, mode=self.p.mode, seed=self.p.seed,
                              wall_seconds=wall,
                              cycles_played=self.referee.cycle - self._started_cycle,
                              **self.counters(), **extra)

    def _world_state_publishers(self) -> int:
        """Publishers of the world state on the graph: 1 (this referee) unless another
        referee or a bag replay shares the domain, which is logged (every 10 s): the
        players answer the newest cycle they hear, so the match would stall unexplained."""
        publishers = self.count_publishers(topics.WORLD_STATE)
        now = time.monotonic()
        if publishers > 1 and now >= self._next_publishers_warning:
            self._next_publishers_warning = now + 10.0
            self.get_logger().error(
                f"{publishers - 1} other publisher(s) of "
                f"{self.resolve_topic_name(topics.WORLD_STATE)}: another referee or a bag "
                f"replay in this ROS domain and namespace; {topics.RIVAL_WORLD_STATE}")
        return publishers

    def _publish_diagnostics(self) -> None:
        c = self.counters()
        _, rate = self._rate()
        score = self.referee.score
        publishers = self._world_state_publishers()
        foreign = c["foreign_publishers"]
        silent = self.protocol.silent(time.monotonic(), self.p.silent_after)
        absent = self.protocol.absent_names()
        self._say_silent(silent)
        level = DiagnosticStatus.ERROR if publishers > 1 or foreign else \
            DiagnosticStatus.WARN if c["misses"]["total"] or silent or absent \
            else DiagnosticStatus.OK
        status = DiagnosticStatus(
            level=level, name=topics.diagnostic_name(self.get_fully_qualified_name()),
            hardware_id="psp_ros",
            message=f"cycle {self.referee.cycle}, score {score[0]}-{score[1]}, "
                    f"misses {c['misses']['total']}"
                    + (f", {publishers} world-state publishers" if publishers > 1 else "")
                    + (f", ignored commands of {foreign_text(foreign)}" if foreign else "")
                    + (f", waiting for {silent_text(silent)}" if silent else "")
                    + (f", not waited for: {', '.join(absent)}" if absent else ""),
        )
        values = {
            "cycle": self.referee.cycle, "score_left": score[0], "score_right": score[1],
            "play_mode": self.referee.play_mode.name.lower(), "mode": self.p.mode,
            "misses_total": c["misses"]["total"], "missed_cycles": c["misses"]["cycles"],
            "misses_right": c["misses"]["right"], "cycles_per_second": round(rate, 1),
        }
        values.update({f"misses_player_{u}": m for u, m in c["misses"]["left"].items()})
        values.update({f"dropped_{k}": v for k, v in c["dropped"].items()})
        values["repeats"] = c["repeats"]
        values["world_state_publishers"] = publishers
        values["foreign_publishers"] = foreign_text(foreign)
        values["silent"] = silent_text(silent)  # "player_3 12.5 s; opponent 12.5 s"
        values["absent"] = ", ".join(absent)
        values["history_served"] = self.history_served
        values.update({f"commands_{k}": v
                       for k, v in self.referee.stats.commands.as_dict().items()})
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray(status=[status])
        # Simulated time, as the world state and /clock: one time line in a bag.
        arr.header.stamp.sec, arr.header.stamp.nanosec = sim_time(self.referee.cycle)
        self._pub_diag.publish(arr)

    def _say_silent(self, silent: dict[str, float]) -> None:
        """Log each node that turns silent (once per cycle it holds up)."""
        said = self._silent_said
        cycle = self.protocol.cycle
        for name, seconds in silent.items():
            if said.get(name) != cycle:
                said[name] = cycle
                self.get_logger().warning(
                    f"{name} has not answered cycle {cycle} for {seconds:g} s (alive but "
                    f"silent, or restarting): the match waits for it up to lockstep_timeout "
                    f"({self.p.lockstep_timeout:g} s)")

    def _end_match(self) -> None:
        self._step_timer.cancel()
        self.write_summary()
        self.get_logger().info("time over: match ended")
        self._publish_diagnostics()
        self.create_wall_timer(max(self.p.linger, 0.001), lambda: self.finish())

    def write_summary(self) -> None:
        """Print the summary as one JSON line (and to ``summary_path``); once."""
        if self._summary_done:
            return
        self._summary_done = True
        line = json.dumps(self.summary(), separators=(",", ":"))
        print(line, flush=True)
        if self.p.summary_path:
            path = Path(self.p.summary_path)
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(line + "\n")
            tmp.replace(path)

    def on_shutdown(self) -> None:
        self.write_summary()


def main(args: list[str] | None = None) -> int:
    parser = node_parser("psp-ros-referee", __doc__.splitlines()[0],
                         params_help(PARAMS, "config/nodes/referee.yaml"))
    return run_node_program(parser, lambda _: [RefereeNode()], args)


if __name__ == "__main__":
    sys.exit(main())
