"""The launcher's own ROS node: the status line, swap requests, child supervision, and
the guard against another match in the same ROS domain.

The status line comes from the referee's ``/diagnostics`` (1 Hz) and the players'
PlanStatus (theta, and whether the 11 learners agree). Each tick (``POLL_S``) the
monitor also looks at the children: a node that refused its configuration stops the
match; one that crashed is started again (``respawn``); the referee's exit ends it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
from typing import TYPE_CHECKING, Any

from psp_ros.launch.processes import exit_text, last_words, signal_group
from psp_ros.ros import topics
from psp_ros.sim.state import CYCLES_PER_SECOND

if TYPE_CHECKING:
    from psp_ros.launch.supervisor import Launcher

POLL_S = 0.25
DEAD_PEER_LEASE_S = 30.0  # a SIGKILLed node is on the graph this long (a 20-s lease)
REFEREE_HEARD_S = 30.0  # a part without the referee stops when it has not heard it so long
STARTING_GRACE_S = 60.0  # a node process this young is not restarted for being silent
ANOTHER_MATCH_WINDOW_S = 15.0  # a launcher looks for another match this long after start
# Before starting anything, how long a launcher looks for a running match. A new
# participant usually hears the others within half a second, but if its first
# announcements go unanswered it hears them at their next periodic announcement, 3 s
# apart in Fast DDS (measured here: 0.35-2.98 s over eight probes of a running match).
DISCOVERY_S = 3.5


def parse_silent(text: str) -> dict[str, float]:
    """The referee's /diagnostics ``silent`` value (``player_3 12.5 s; opponent 12.5 s``)
    as node name -> seconds; what does not parse is left out."""
    found: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(";"))):
        name, _, rest = part.partition(" ")
        with contextlib.suppress(ValueError):
            found[name] = float(rest.removesuffix(" s"))
    return found


def world_state_publishers(node: Any) -> int:
    """How many publishers of the world state of ``node``'s namespace it sees (one per
    match): another match's referee, whatever its node name, or a bag replayed into
    this domain and namespace."""
    return node.count_publishers(topics.WORLD_STATE)


def another_match_text(env: dict[str, str], namespace: str, found: str) -> str:
    """The launcher's one line when another match holds its ROS domain and namespace."""
    from psp_ros.ros.transport import domain_shown

    return (f"error: another psp_ros match, or another publisher of the world state such "
            f"as a bag replay, is running in ROS_DOMAIN_ID {domain_shown(env)} under "
            f"namespace {namespace} ({found}): stop it, or give this match a namespace of "
            f"its own (launch --namespace /m2, or namespace in the launch config) or a "
            f"domain of its own (ros_domain_id, or ROS_DOMAIN_ID)")


def another_match_before_start(launcher: Launcher, context: Any) -> bool:
    """Is a match already running in our domain? Then say so and start nothing.

    A newcomer's nodes would hear the other match's world states and answer them,
    racing that match's own players; refusing before any child starts leaves the
    other match alone. It costs every launch ``DISCOVERY_S`` when no other match is
    there. Matches started at the same moment are still caught by the monitor's
    check in the first ``ANOTHER_MATCH_WINDOW_S`` seconds (both stop).
    """
    import rclpy

    ns = launcher.cfg.namespace
    node = rclpy.create_node(f"_psp_launch_probe_{os.getpid()}", namespace=ns,
                             context=context, start_parameter_services=False,
                             enable_rosout=False)
    try:
        deadline = time.monotonic() + DISCOVERY_S
        while time.monotonic() < deadline:
            if world_state_publishers(node):
                launcher.say(another_match_text(
                    launcher.env, ns, f"a node publishes "
                    f"{topics.qualified(topics.WORLD_STATE, ns)}; nothing was started"))
                return True
            time.sleep(0.05)
        return False
    finally:
        node.destroy_node()


class Monitor:
    """The launcher's own node: status line, swap requests, child supervision."""

    def __init__(self, launcher: Launcher, context: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from psp_ros_msgs.msg import PlanStatus
        from rclpy.node import Node
        from rclpy.task import Future
        from std_msgs.msg import String

        from psp_ros.ros import qos
        from psp_ros.ros.runtime import make_executor
        from psp_ros.ros.status import StatusBoard

        self.launcher = launcher
        self.node = Node(topics.LAUNCHER_NODE, namespace=launcher.cfg.namespace,
                         context=context)
        # This match's referee's report: every match's referee shares /diagnostics.
        self._diag_name = topics.diagnostic_name(
            topics.qualified(topics.REFEREE_NODE, launcher.cfg.namespace))
        self.executor = make_executor(context=context)
        self.executor.add_node(self.node)
        self.done = Future()
        self.code = 0
        self._diag: dict[str, str] = {}
        self._since_swap: tuple[int, int, int] | None = None  # (cycle, score) at the last
        self._String = String
        self.board = StatusBoard(launcher.cfg.players)
        launcher._board = self.board
        for unum in launcher.cfg.players:
            self.node.create_subscription(PlanStatus, topics.player_status(unum),
                                          self._on_status, qos.STATUS_SUB_QOS)
        # The status line comes from /diagnostics (1 Hz), not from the world state: a
        # reader of the per-cycle stream costs the referee one more send every cycle
        # and this process a wake-up per cycle, on a machine whose cores the match needs.
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diag,
                                      qos.DIAGNOSTICS_QOS)
        self.node.create_subscription(String, topics.SWAP_REQUEST, self._on_swap,
                                      qos.CONTROL_QOS)
        self._swap_result = self.node.create_publisher(String, topics.SWAP_RESULT,
                                                       qos.CONTROL_QOS)
        self._expected = self.node.create_publisher(String, topics.OPPONENT_EXPECTED,
                                                    qos.OPPONENT_EXPECTED_QOS)
        self._started = time.monotonic()
        self._last_graph_check = 0.0
        self._status_every = 0.5 if (launcher.status_stream is not None
                                     and launcher.status_stream.isatty()) else 5.0
        self._last_status = 0.0
        self._warned_publishers = False
        self._foreign_said: set[str] = set()
        self._killed_silent: set[tuple[str, int]] = set()
        self._diag_at: float | None = None  # when the referee's /diagnostics last came
        self.node.create_timer(POLL_S, self._tick)

    def _on_status(self, msg: Any) -> None:
        from psp_ros.ros.status import PlayerStatus

        self.board.add(PlayerStatus.from_msg(msg))

    def _on_diag(self, msg: Any) -> None:
        for status in msg.status:
            if status.name == self._diag_name:
                self._diag = {kv.key: kv.value for kv in status.values}
                self._diag_at = time.monotonic()

    def _on_swap(self, msg: Any) -> None:
        try:
            cycle: int | None = int(self._diag["cycle"])
        except (KeyError, ValueError):
            cycle = None  # before the referee's first /diagnostics
        result = self.launcher.swap_opponent(msg.data.strip(), at_cycle=cycle)
        if result.startswith("ok"):  # whose commands the referee takes from now on
            self._expected.publish(self._String(
                data="" if self.launcher.external else topics.OPPONENT_NODE))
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
        if referee is None and not launcher.cfg.runs("referee") and all(
                not c.running() and c.reported for c in launcher.children.values()):
            # Part of a match (``nodes``) whose referee runs elsewhere: over when every
            # node here has ended (the players at TIME_OVER) and none is to be restarted.
            codes = [c.proc.returncode for c in launcher.children.values()]
            self.code = next((c for c in codes if c), 0)
            self.done.set_result(True)
            return
        if referee is not None and not referee.running():
            code = referee.proc.returncode
            if code != 0:
                launcher.say(f"referee {exit_text(code, referee.log_path)}; see "
                             f"{referee.log_path}")
                if launcher.respawn(referee):
                    launcher.say(f"referee started again from its latest checkpoint "
                                 f"({referee.respawns} of {launcher.cfg.respawn}): every "
                                 f"node goes back there, and the match goes on")
                    self._diag = {}
                    return
            self.code = code
            self.done.set_result(True)
            return
        self._restart_silent()
        if self._other_host_missing(time.monotonic()):
            self.code = 1
            self.done.set_result(True)
            return
        now = time.monotonic()
        if now - self._started < ANOTHER_MATCH_WINDOW_S and not self._referee_restarted() \
                and now - self._last_graph_check >= 1.0:
            self._last_graph_check = now
            if self._another_match():
                self.code = 1
                self.done.set_result(True)
                return
        self._warn_other_publishers()
        self._warn_foreign_publishers()
        if now - self._last_status >= self._status_every:
            self._last_status = now
            line = self.status_line()
            if line:
                launcher.show_status(line)

    def _other_host_missing(self, now: float) -> bool:
        """A match split over hosts (``nodes``) whose other part is not there: say so and
        stop, rather than play a match of no-ops or wait forever.

        Without the referee here: no /diagnostics from it within ``startup_timeout`` +
        ``REFEREE_HEARD_S`` of the start, or none for ``REFEREE_HEARD_S`` once heard.
        Without the players here: the referee kicked off with every player absent."""
        launcher = self.launcher
        cfg = launcher.cfg
        from psp_ros.ros.transport import domain_shown

        where = (f"ROS_DOMAIN_ID {domain_shown(launcher.env)}, ROS_AUTOMATIC_DISCOVERY_RANGE "
                 f"{launcher.env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET (unset)')}")
        if not cfg.runs("referee"):
            heard = self._diag_at
            limit = REFEREE_HEARD_S if heard else cfg.startup_timeout + REFEREE_HEARD_S
            if now - (heard or self._started) < limit:
                return False
            what = "has been silent" if heard else "was never heard"
            launcher.say(f"error: the referee {what} for {now - (heard or self._started):.0f} "
                         f"s: is the host with --nodes referee running, in the same "
                         f"{where}? (docs/ros.md, Several hosts); stopping")
            return True
        if not cfg.runs("players") and self._diag.get("cycle", "0") != "0":
            absent = set(filter(None, self._diag.get("absent", "").split(", ")))
            if {f"player_{u}" for u in cfg.players} <= absent:
                launcher.say(f"error: no player answered by the kick-off: is the host with "
                             f"--nodes players running, in the same {where}? (docs/ros.md, "
                             f"Several hosts); stopping")
                return True
        return False

    def _restart_silent(self) -> None:
        """Kill a node process the referee reports silent (alive, yet holding up the
        match) for ``restart_silent`` seconds or more; a process started during the match
        (restarted, or swapped in) only once it is older than that and
        ``STARTING_GRACE_S`` (on a loaded 2-core machine 11 PSP players take up to ~20 s
        to start). The crash path above then starts it again, and it catches up from
        its checkpoint."""
        launcher = self.launcher
        limit = launcher.cfg.restart_silent
        if not limit:
            return
        for name, seconds in parse_silent(self._diag.get("silent", "")).items():
            child = launcher.child_of_node(name)
            if seconds < limit or child is None or not child.running():
                continue
            # One started during the match (again, or swapped in) may still be starting:
            # loading its brain, catching up. (The first ones started before kick-off.)
            late = child.respawns > 0 or child.started_at > launcher.started_at + 5.0
            if child.age() < limit + (STARTING_GRACE_S if late else 0.0):
                continue
            key = (child.name, child.pid)
            if key in self._killed_silent:
                continue
            self._killed_silent.add(key)
            launcher.say(f"{name} has held up cycle {self._diag.get('cycle', '?')} for "
                         f"{seconds:g} s without answering (restart_silent "
                         f"{limit:g} s): restarting {child.name}")
            signal_group(child, signal.SIGKILL)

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

    def _warn_foreign_publishers(self) -> None:
        """Once per node: the referee ignores commands that a node not of this match
        publishes on a command topic (its /diagnostics name them)."""
        for who in filter(None, self._diag.get("foreign_publishers", "").split("; ")):
            if who not in self._foreign_said:  # "NODE on TOPIC"
                self._foreign_said.add(who)
                self.launcher.say(f"error: {who} is not a node of this match: the referee "
                                  f"ignores its commands (stop it, or run it in another "
                                  f"ROS_DOMAIN_ID)")

    def _referee_restarted(self) -> bool:
        """Whether this launcher's referee was started again less than a DDS lease ago:
        the dead one's publisher of the world state then stays on the graph (Fast DDS
        forgets a participant that died without a goodbye after its 20-s lease), and a
        second publisher is no other match."""
        referee = self.launcher.children.get("referee")
        return referee is not None and referee.respawns > 0 and \
            referee.age() < DEAD_PEER_LEASE_S

    def _warn_other_publishers(self) -> None:
        """Once, when the referee reports that another node publishes the world state
        (after our first seconds a match goes on: its players follow its own referee
        only, but the other publisher is a mistake to say)."""
        try:
            publishers = int(self._diag.get("world_state_publishers", "1"))
        except ValueError:
            return
        if publishers > 1 and not self._warned_publishers and not self._referee_restarted():
            self._warned_publishers = True
            from psp_ros.ros.transport import domain_shown

            ns = self.launcher.cfg.namespace
            self.launcher.say(
                f"warning: {publishers} publishers of "
                f"{topics.qualified(topics.WORLD_STATE, ns)}: another referee or a bag "
                f"replay is in ROS_DOMAIN_ID {domain_shown(self.launcher.env)} under "
                f"namespace {ns}; {topics.RIVAL_WORLD_STATE}")

    def _another_match(self) -> bool:
        """In our first seconds: does a second node publish the world state (another
        match here)?

        Two matches in one ROS domain hear each other's topics, and the one starting
        stalls; it stops with a message instead. Only a launcher in its first
        ``ANOTHER_MATCH_WINDOW_S`` seconds looks (discovery takes a second or two), so
        a match that has been running longer never stops for a newcomer. (Waiting for
        our own kick-off instead was not enough: the newcomer's players can answer, and
        its referee kick off, before the other referee has been discovered.)
        """
        publishers = world_state_publishers(self.node)
        if publishers < 2:
            return False
        ns = self.launcher.cfg.namespace
        self.launcher.say(another_match_text(
            self.launcher.env, ns,
            f"{publishers} publishers of {topics.qualified(topics.WORLD_STATE, ns)}"))
        return True

    def status_line(self) -> str | None:
        """The live status line, from the referee's last /diagnostics (None before it)."""
        d = self._diag
        try:
            cycle, left, right = (int(d[k]) for k in ("cycle", "score_left", "score_right"))
        except (KeyError, ValueError):
            return None
        from psp_ros.experiments.match import goals_per_100s

        opponent = self.launcher.opponent_now
        if self.launcher.external:  # is the user's node there, and how has it done?
            there = self.node.count_publishers(topics.RIGHT_COMMAND) > 0
            opponent += (f" ({'connected' if there else 'not connected'}, "
                         f"{d.get('misses_right', '?')} cycles missed)")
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
                parts.append(f"theta@{latest.decision_index} "
                             f"{theta_text(latest.theta, 3)}")
            parts.append(self.board.agreement().brief())
        if d.get("silent"):
            parts.append(f"waiting for {d['silent']}")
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
