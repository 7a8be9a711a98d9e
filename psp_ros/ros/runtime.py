"""What every node process shares: the executor, the main loop, clean exits, parent death.

``run_nodes`` is the body of every node's ``main``: it initialises rclpy with the
process arguments (so ``--ros-args -p ...`` and ``--params-file`` reach the nodes),
builds the nodes, spins them until each has finished (``PspNode.done``) or the
process is interrupted, and turns start-up errors into one line and exit code 2.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import faulthandler
import inspect
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import rclpy
import yaml
from psp_ros_msgs.msg import WorldState as WorldStateMsg
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.timer import Timer
from rclpy.utilities import remove_ros_args

from psp_ros.config import ConfigError
from psp_ros.ros import qos, topics
from psp_ros.ros.checkpoints import crash_due, due
from psp_ros.ros.codec import world_state_from_serialized
from psp_ros.ros.lockstep import Reply, Step, responder_step
from psp_ros.ros.params import NodeConfigError
from psp_ros.ros.scheduling import apply_scheduling
from psp_ros.ros.senders import GidNames, Sender, SenderBinding, gid_key, node_fqn
from psp_ros.ros.transport import domain_id_problem, use_default_transport
from psp_ros.sim.state import PlayMode, WorldState

EXIT_OK = 0
EXIT_CONFIG = 2
EXIT_INTERRUPTED = 130
PARENT_PID_ENV = "PSP_ROS_PARENT_PID"
EXECUTOR_ENV = "PSP_ROS_EXECUTOR"  # "events" (default) or "single"
_PR_SET_PDEATHSIG = 1
_SPIN_SLICE_S = 1.0
_LOGGED_DROPS = 10  # a node logs its first bad world states, then one in a thousand
# Longest wait at the end for readers to acknowledge what a node process published
# (flush_publishers): well inside STOP_GRACE_S, the time a stopping node has.
FLUSH_S = 1.0
RECORDING_FLUSH_S = 4.0  # the same, when a recorder reads the match (flush_seconds)
TEARDOWN_S = 8.0  # the middleware's teardown at a normal end: bounded (teardown_guard)
TEARDOWN_CUT = "the middleware's teardown still runs"  # what a node says when it gives up on it
STOP_GRACE_S = 10.0  # a stopped node process alive this long after the signal ends


class PspNode(Node):
    """A Node with a ``done`` future: set it to end the node's process cleanly."""

    def __init__(self, name: str, **kwargs) -> None:
        kwargs.setdefault("namespace", "/psp")
        super().__init__(name, **kwargs)
        self.done: Future = Future()
        self.exit_code = EXIT_OK
        self._wall_clock = Clock(clock_type=ClockType.STEADY_TIME)

    def create_wall_timer(self, period_s: float, callback: Callable[[], object]) -> Timer:
        """A timer on the steady clock, as rclcpp's ``create_wall_timer``: it fires
        whatever ``use_sim_time`` says. The referee's timers need it: with sim time its
        node clock would follow /clock, which only the referee publishes, and only once
        those timers have run."""
        return self.create_timer(period_s, callback, clock=self._wall_clock)

    def on_shutdown(self) -> None:
        """Called once before the node is destroyed (end of spin, signal, or error)."""

    def finish(self, code: int = EXIT_OK) -> None:
        if not self.done.done():
            self.exit_code = code
            self.done.set_result(code)


class LockstepResponder(PspNode):
    """A node that answers every cycle's world state once: the player and opponent nodes.

    The rule of the lockstep protocol lives here, not in each node's callback: a new
    cycle is answered by ``answer(state)`` (returning the message to publish, or
    its serialized bytes, which ``publish`` sends as they are); the
    referee republishes cycle 0 until every node has answered, so a repeated cycle gets
    the same message again without asking the brain (late starters cannot change the
    match); older cycles are ignored; TIME_OVER calls ``on_time_over`` and, if
    ``exit_on_time_over``, ends the node. An undecodable message is counted and dropped.

    With checkpoints (``keep_checkpoints``; psp_ros.ros.checkpoints) the node also saves
    its state (``save_state``) every ``checkpoint_every`` cycles, and comes back from a
    crash by itself: started again, it sees the open cycle t of a match it played
    before, loads its latest checkpoint c, asks the referee's history service for the
    world states c..t-1, replays them through its brain (``answer``, nothing sent) and
    answers t. The referee waits for it meanwhile. A referee restarted from its own
    checkpoint c publishes cycle c again: a node already past c goes back to its
    checkpoint at c. A node that joins a match it never played (no checkpoint of its
    own, e.g. a swapped-in opponent) plays from the cycle it joins.

    The node subscribes to the world state through a ``StateFanOut`` of its own, or
    (``subscribe=False``) is fed by one shared with the other responders of its process.
    """

    def __init__(self, name: str, **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.last_cycle = -1
        self.bad_states = 0
        self._answer_pub = None
        self._answer_msg = None
        self._exit_on_time_over = True
        self.checkpoints = None  # a CheckpointStore, with keep_checkpoints
        self.checkpoint_every = 0
        self.replaying = False  # answer() is replaying the referee's history
        self.rejoins: list[dict] = []  # how each catch-up went (the node's log says it too)
        self._catch_up: CatchUp | None = None

    def respond_on(self, publisher, exit_on_time_over: bool, subscribe: bool = True) -> None:
        """Answer on ``publisher``; subscribe to the world state unless a fan-out feeds us."""
        self._answer_pub = publisher
        self._exit_on_time_over = exit_on_time_over
        if subscribe:
            self.fan_out = StateFanOut(self, [self])

    def keep_checkpoints(self, folder: str, every: int, fingerprint: str) -> None:
        """Save this node's state in ``folder`` every ``every`` cycles, and come back from
        them after a crash (see the class)."""
        from psp_ros.ros.checkpoints import CheckpointStore

        self.checkpoints = CheckpointStore(folder, self.get_name(), fingerprint)
        self.checkpoint_every = every
        self._catch_up = CatchUp(self)

    def answer(self, state: WorldState) -> object:
        """The message answering ``state`` (a new cycle); subclasses define it."""
        raise NotImplementedError

    def save_state(self) -> bytes:
        """Everything this node carries between cycles (its brain's state), for a
        checkpoint; nodes with checkpoints define it, with ``load_state``."""
        raise NotImplementedError

    def load_state(self, data: bytes) -> None:
        """Continue from ``save_state``'s bytes."""
        raise NotImplementedError

    def on_time_over(self, cycle: int) -> None:
        """Called once when the referee announces TIME_OVER."""

    def drop_bad_state(self, exc: ValueError) -> None:
        """Count a world state that could not be decoded, and log the first ones (and
        every thousandth: a flood of them must not flood the log too)."""
        self.bad_states += 1
        if self.bad_states <= _LOGGED_DROPS or self.bad_states % 1000 == 0:
            self.get_logger().warning(f"bad world state dropped ({self.bad_states} so far): "
                                      f"{exc}")

    def respond(self, state: WorldState) -> object | None:
        """Apply the lockstep rule above to one decoded world state; the answer to send.

        Returns the message (or serialized bytes) to publish on this node's answer
        topic, or None when the state asks for no answer (an older cycle, TIME_OVER,
        a catch-up under way).
        ``state`` may be shared with the other nodes of a ``StateFanOut``: it is read,
        never changed (team brains treat their observation as read-only, as the
        headless ``Match`` relies on too).
        """
        catch_up = self._catch_up
        if catch_up is None:
            step = responder_step(state.cycle, self.last_cycle)
        else:
            step = catch_up.step(state)
        if step.reply is Reply.REPEAT:
            return self._answer_msg  # a republished cycle (None before any answer)
        if step.reply is Reply.PLAY:
            return self.play(state)
        return None

    def play(self, state: WorldState) -> object | None:
        """Act on a new cycle (after a checkpoint, if one is due): the answer, or None at
        TIME_OVER."""
        cycle = state.cycle
        if self.checkpoints is not None and not self.replaying:
            if due(cycle, self.checkpoint_every):
                self.checkpoints.save(cycle, self.save_state())
            crash = crash_due(self.checkpoints.name, cycle, self.checkpoints.folder)
            if crash is not None:
                os.kill(os.getpid(), crash)  # a test's crash or hang (CRASH_ENV)
        self.last_cycle = cycle
        if state.play_mode is PlayMode.TIME_OVER:
            self.on_time_over(cycle)
            if self._exit_on_time_over:
                self.finish()
            return None
        self._answer_msg = self.answer(state)
        return self._answer_msg

    def send(self, answer: object) -> None:
        """Publish an answer of ``respond`` on this node's answer topic."""
        self._answer_pub.publish(answer)

    def on_world_state(self, state: WorldState) -> None:
        """Respond to one decoded world state and send the answer, if any, at once."""
        answer = self.respond(state)
        if answer is not None:
            self.send(answer)


CATCH_UP_RETRY_S = 2.0  # a history request unanswered this long is sent again


class CatchUp:
    """How a responder with checkpoints gets back into step: the I/O of the rule that
    psp_ros.ros.lockstep.responder_step decides (loading the node's checkpoints, asking
    the referee's history service, replaying its answer).

    ``step(state)`` is asked with every world state: a PLAY or REPEAT when the node is
    in step or has just loaded the checkpoint of this cycle; IGNORE while a catch-up is
    under way (the referee republishes the open cycle meanwhile, and the last one heard
    is answered once caught up). The history is asked for once the service is there,
    and again after ``CATCH_UP_RETRY_S``.
    """

    def __init__(self, node: LockstepResponder) -> None:
        from psp_ros_msgs.srv import History

        self.node = node
        self._History = History
        self.client = node.create_client(History, topics.HISTORY_SERVICE)
        self.pending: WorldState | None = None  # the open cycle to answer once caught up
        self.asked_at: float | None = None
        self.first = 0  # the first cycle still to replay
        self.started_from = 0  # the first cycle of this catch-up
        self.asked_last = -1  # the last cycle asked for
        self.replayed = 0
        self.started_at = 0.0

    def step(self, state: WorldState) -> Step:
        from psp_ros.ros.checkpoints import CheckpointError

        node = self.node
        if self.pending is not None:
            if state.cycle >= self.pending.cycle:
                self.pending = state
            self._ask()
            return Step(Reply.IGNORE)
        cycle = state.cycle
        if cycle in (node.last_cycle, node.last_cycle + 1) \
                or state.play_mode is PlayMode.TIME_OVER:  # in step (or the end, anyway)
            return responder_step(cycle, node.last_cycle)
        try:  # out of step: the node's checkpoints decide (listed only now)
            step = responder_step(cycle, node.last_cycle,
                                  checkpoints=node.checkpoints.cycles())
            if step.checkpoint is not None:
                self._load(node.checkpoints.load(step.checkpoint))
        except CheckpointError as exc:
            node.get_logger().error(f"{exc}; plays on from cycle {cycle} without it")
            return Step(Reply.PLAY)
        if step.reply is Reply.LOAD:  # at this very cycle: play it
            node.rejoins.append({"from": cycle, "to": cycle, "replayed": 0, "seconds": 0.0})
            return Step(Reply.PLAY)
        if step.reply is Reply.IGNORE and cycle < node.last_cycle:
            node.get_logger().error(
                f"the referee went back to cycle {cycle}, and this node has no "
                f"checkpoint of it: ignoring the referee until it is past cycle "
                f"{node.last_cycle}", throttle_duration_sec=5.0)
        if step.reply is Reply.PLAY and node.last_cycle < 0 < cycle:
            node.get_logger().info(f"joins at cycle {cycle}, with no checkpoint of its "
                                   f"own: plays from here")
        if step.reply is not Reply.CATCH_UP:
            return step
        self.first = self.started_from = step.first
        self.replayed = 0
        self.pending = state
        self.started_at = time.monotonic()
        self.asked_at = None
        self._ask()
        return Step(Reply.IGNORE)

    def _load(self, checkpoint) -> None:
        node = self.node
        went_back = checkpoint.cycle <= node.last_cycle
        node.load_state(checkpoint.payload)
        node.last_cycle = checkpoint.cycle - 1
        node._answer_msg = None
        if went_back:
            node.get_logger().warning(f"the referee went back to cycle {checkpoint.cycle} "
                                      f"(restarted from its checkpoint): so does this node, "
                                      f"from its own")

    def _ask(self) -> None:
        now = time.monotonic()
        if self.asked_at is not None and now - self.asked_at < CATCH_UP_RETRY_S:
            return
        if not self.client.service_is_ready():
            return  # asked again with the next republished world state
        self.asked_at = now
        last = self.pending.cycle - 1
        self.asked_last = last
        request = self._History.Request(first_cycle=self.first, last_cycle=last)
        self.client.call_async(request).add_done_callback(self._on_history)
        self.node.get_logger().info(f"catching up: asking the referee for cycles "
                                    f"{self.first}..{last}")

    def _on_history(self, future: Future) -> None:
        from rclpy.serialization import serialize_message

        node = self.node
        if self.pending is None:
            return  # a late answer to a request sent again
        response = future.result()
        if response is None or not response.ok:
            why = "no answer" if response is None else response.message
            node.get_logger().error(f"cannot catch up from cycle {self.first}: the referee "
                                    f"{why}; plays on from cycle {self.pending.cycle} as it is")
            self._finish(0)
            return
        states = [world_state_from_serialized(serialize_message(m)) for m in response.states]
        if [s.cycle for s in states] != list(range(self.first, self.asked_last + 1)):
            return  # not the cycles asked for now (an older request): wait for the next
        node.replaying = True
        try:
            for past in states:
                node.play(past)
        finally:
            node.replaying = False
        self.replayed += len(states)
        self.first = self.asked_last + 1
        if self.first < self.pending.cycle:  # the match went on meanwhile (realtime)
            self.asked_at = None
            self._ask()
            return
        self._finish(self.replayed)

    def _finish(self, replayed: int) -> None:
        node = self.node
        pending, self.pending = self.pending, None
        seconds = time.monotonic() - self.started_at
        node.rejoins.append({"from": self.started_from, "to": pending.cycle,
                             "replayed": replayed, "seconds": round(seconds, 3)})
        if replayed:
            node.get_logger().warning(f"caught up: replayed cycles {self.started_from}.."
                                      f"{pending.cycle - 1} in {seconds:.2f} s; answers "
                                      f"cycle {pending.cycle}")
        node.last_cycle = max(node.last_cycle, pending.cycle - 1)
        node.on_world_state(pending)


class _WithSender:
    """A subscription callback ``callback(data, publisher_gid)`` that rclpy runs with
    the sample's message info, under every executor.

    rclpy picks "with message info" for a callback that takes two arguments. The
    SingleThreadedExecutor then passes (message, info); rclpy 9.1's EventsExecutor
    passes the (message, info) tuple as one argument. This callable declares two
    parameters and takes either form.
    """

    __signature__ = inspect.Signature([
        inspect.Parameter("msg", inspect.Parameter.POSITIONAL_ONLY),
        inspect.Parameter("info", inspect.Parameter.POSITIONAL_ONLY)])

    def __init__(self, callback: Callable[[bytes, bytes], None]) -> None:
        self.callback = callback

    def __call__(self, *args: object) -> None:
        data, info = args if len(args) == 2 else args[0]
        self.callback(data, gid_key(info["publisher_gid"]["data"]))


def subscribe_with_sender(node: Node, msg_type: type, topic: str,
                          callback: Callable[[bytes, bytes], None], qos_profile):
    """A raw subscription whose callback gets each sample's bytes and its publisher's
    GID (16 bytes, as the graph's endpoint info gives it: ``senders.gid_key``)."""
    return node.create_subscription(msg_type, topic, _WithSender(callback), qos_profile,
                                    raw=True)


_UNKNOWN_NAME = "_NODE_NAME_UNKNOWN_"  # rmw's name of an endpoint whose node it has not met


def publisher_names(node: Node) -> GidNames:
    """The node names of each topic's publishers by GID, from ``node``'s graph. An
    endpoint is discovered before its node's name arrives: until then it has rmw's
    placeholder name, and is left out (asked again later), not taken as a node."""
    def lookup(topic: str) -> list[tuple[bytes, str]]:
        return [(gid_key(info.endpoint_gid), node_fqn(info.node_namespace, info.node_name))
                for info in node.get_publishers_info_by_topic(topic)
                if info.node_name != _UNKNOWN_NAME]

    return GidNames(lookup, time.monotonic)


REFEREE_SILENT_S = 2.0  # a bound referee silent this long may be replaced by a new one


class StateFanOut:
    """One world-state subscription for the lockstep responders of one process (for a
    responder alone, its own).

    With 11 player nodes in one process, 11 subscriptions would each receive, take,
    acknowledge and decode the same message every cycle; the fan-out subscribes once
    (on ``host``, one of the nodes), decodes once, and hands the same read-only domain
    state to every responder in turn, which then applies its own lockstep rule and
    its own brain exactly as if it had subscribed itself. Each node stays its own
    rclpy Node with its own publishers, parameters and brain; only the reception of
    the world state, which is the same bytes for all, is shared.

    With ``send_together`` (the default) each node still publishes its own answer on
    its own topic, but only once every node of the process has answered the cycle,
    one after another. Sent as each is computed, every command wakes the referee in
    the middle of the process's work, and on 2 cores those wake-ups preempt the nodes
    still computing; the referee cannot step before the last command anyway. Measured
    in docs/performance.md: about a fifth more lockstep cycles a second for 11 nodes.
    """

    def __init__(self, host: PspNode, responders: Sequence[LockstepResponder],
                 send_together: bool = True) -> None:
        if not responders:
            raise ValueError("a fan-out needs at least one responder")
        self.responders = tuple(responders)
        self.send_together = send_together
        self.host = host
        # Only the match's referee drives the responders: a second publisher of the world
        # state (another match, a bag replayed into this domain) is ignored and named.
        self.topic = host.resolve_topic_name(topics.WORLD_STATE)  # /psp/world_state
        self.referee = SenderBinding(self.topic,
                                     node_fqn(host.get_namespace(), topics.REFEREE_NODE))
        self._names = publisher_names(host)
        self._heard_at = 0.0
        self.subscription = subscribe_with_sender(host, WorldStateMsg, topics.WORLD_STATE,
                                                  self._on_state, qos.WORLD_STATE_QOS)

    def _from_referee(self, gid: bytes) -> bool:
        """Whether a world state of publisher ``gid``, not the bound one (``_on_state``
        compares that first), is the match's referee's."""
        binding = self.referee
        now = time.monotonic()
        silent = now - self._heard_at >= REFEREE_SILENT_S
        verdict = binding.judge(gid, self._names.name(self.topic, gid),
                                stalled=silent, answered=not silent)
        if verdict is Sender.BOUND:
            self._heard_at = now
            if binding.binds > 1:
                self.host.get_logger().warning(
                    f"following a new referee on {self.topic}: {binding.bound_name}")
            return True
        for name in binding.new_foreign():
            self.host.get_logger().error(
                f"{name} publishes on {self.topic} and is not this match's referee "
                f"({binding.expected}): its world states are ignored (another match or a "
                f"replay in this ROS domain and namespace?)")
        return False

    def _on_state(self, data: bytes, gid: bytes) -> None:
        if gid != self.referee.bound and not self._from_referee(gid):
            return
        self._heard_at = time.monotonic()
        try:
            state = world_state_from_serialized(data)
        except ValueError as exc:
            for r in self.responders:
                r.drop_bad_state(exc)
            return
        if not self.send_together:
            for r in self.responders:
                r.on_world_state(state)
            return
        answers: list[tuple[LockstepResponder, object]] = []
        try:
            for r in self.responders:
                answer = r.respond(state)
                if answer is not None:
                    answers.append((r, answer))
        finally:  # a node that fails must not hold back the answers of the others
            for r, answer in answers:
                r.send(answer)


def make_executor(context=None):
    """rclpy's EventsExecutor (about twice as fast here), else a SingleThreadedExecutor."""
    if os.environ.get(EXECUTOR_ENV, "events") != "single":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor(context=context)
        except (ImportError, AttributeError, RuntimeError):
            pass
    return SingleThreadedExecutor(context=context)


def spin_until(executor, future: Future, timeout: float | None = None) -> bool:
    """Spin ``executor`` until ``future`` is done or ``timeout`` s pass; True if done.

    Always in bounded slices: rclpy 9.1's EventsExecutor busy-loops forever (100 % CPU,
    never returning) in ``spin_until_future_complete`` without a timeout.
    """
    deadline = None if timeout is None else time.monotonic() + timeout
    while not future.done():
        left = _SPIN_SLICE_S if deadline is None else min(_SPIN_SLICE_S,
                                                           deadline - time.monotonic())
        if left <= 0:
            break
        executor.spin_until_future_complete(future, timeout_sec=left)
    return future.done()


def die_with_parent() -> None:
    """Ask Linux to SIGTERM this process when the launcher that started it dies.

    Only for children of the launcher (it sets PSP_ROS_PARENT_PID). If the parent has
    already gone before the request was armed, exit at once: never an orphan.
    """
    parent = os.environ.get(PARENT_PID_ENV)
    if not parent or not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != int(parent):
        os._exit(EXIT_INTERRUPTED)


def node_parser(prog: str, description: str, epilog: str) -> argparse.ArgumentParser:
    """The argument parser of a node program: its own options go here, ROS arguments
    after ``--ros-args``; ``epilog`` lists its parameters (``params_help``)."""
    from psp_ros.args import OneLineParser

    return OneLineParser(prog=prog, description=description, epilog=epilog,
                         formatter_class=argparse.RawDescriptionHelpFormatter)


def run_node_program(parser: argparse.ArgumentParser,
                     build: Callable[[argparse.Namespace], Sequence[PspNode]],
                     args: list[str] | None,
                     check: Callable[[argparse.Namespace, list[str]], str | None] | None = None
                     ) -> int:
    """``main`` of every node program: the ROS arguments are checked and set apart, the
    rest parsed by ``parser`` (``--help`` prints it and starts nothing; an unknown
    option is refused), ``check(options, argv)`` may refuse them in one line, then the
    nodes ``build(options)`` makes run (``run_nodes``)."""
    argv = list(sys.argv if args is None else args)
    prog = parser.prog
    plain = strip_ros_args(prog, argv)
    if plain is None:
        return EXIT_CONFIG
    try:
        opts = parser.parse_args(plain[1:])
    except SystemExit as exc:
        return EXIT_CONFIG if exc.code else 0
    problem = check(opts, argv) if check is not None else None
    if problem:
        print(f"{prog}: error: {problem}", file=sys.stderr)
        return EXIT_CONFIG
    return run_nodes(prog, lambda: build(opts), argv)


def strip_ros_args(prog: str, argv: Sequence[str]) -> list[str] | None:
    """``argv`` without its ROS arguments, or None after printing one line when they are
    wrong: a bad ``--ros-args`` or params file (``ros_args_error_text``), or a ROS
    argument given before ``--ros-args`` (``misplaced_ros_args``)."""
    try:
        plain = remove_ros_args(list(argv))
    except Exception as exc:  # rclpy raises RCLInvalidROSArgsError, UnknownROSArgsError
        print(f"{prog}: error: {ros_args_error_text(exc, prog)}", file=sys.stderr)
        return None
    misplaced = misplaced_ros_args(plain[1:])
    if misplaced:
        print(f"{prog}: error: {misplaced}", file=sys.stderr)
        return None
    return plain


def ros_arg_values(argv: Sequence[str], flags: tuple[str, ...]) -> list[str]:
    """The values of ``flags`` (``-r``, ``--params-file``, ...) among ``argv``'s ROS
    arguments: after ``--ros-args``, before a closing ``--``."""
    values, inside, previous = [], False, ""
    for token in argv:
        if token == "--ros-args":
            inside = True
        elif token == "--":
            inside = False
        elif inside and previous in flags:
            values.append(token)
        previous = token
    return values


def node_name_remap(argv: Sequence[str]) -> str | None:
    """The remap rule in ``argv``'s ROS arguments that renames every node of the process
    (``-r __node:=NAME``, ``__name``), if any; one that names its node
    (``player_3:__node:=NAME``) renames that node only and is not returned."""
    return next((rule for rule in ros_arg_values(argv, ("-r", "--remap"))
                 if rule.startswith(("__node:=", "__name:="))), None)


# ROS arguments a user may write without --ros-args (rcl then leaves them to the
# program: a node would start without them, or its argparse refuse them with no hint).
_ROS_FLAGS = ("-p", "--param", "--params-file", "-r", "--remap")
_ROS_ARGS_HELP = ("ROS arguments are -p NAME:=VALUE, --params-file FILE, -r FROM:=TO and "
                  "--log-level LEVEL; end them with -- before the program's own options")
_C_LOCATION = re.compile(r"\s*,?\s*at /\S+\.c(?:pp)?:\d+")
_RCL_PREFIX = re.compile(r"^(Failed to parse ROS arguments|failed to initialize rcl): ")
_EXAMPLES = {"-p": "-p unum:=7", "--param": "--param unum:=7", "-r": "-r __ns:=/other",
             "--remap": "--remap __ns:=/other", "--params-file": "--params-file FILE",
             "--log-level": "--log-level info"}
# A node's example params file in config/nodes/ and an example of its node name.
_NODE_FILES = {"psp-ros-player": ("player", "/psp/player_3"),
               "psp-ros-players": ("player", "/psp/player_3"),
               "psp-ros-referee": ("referee", "/psp/referee"),
               "psp-ros-opponent": ("opponent", "/psp/opponent")}


def misplaced_ros_args(plain: Sequence[str]) -> str | None:
    """One line when program arguments (``argv`` without its ROS arguments, and without
    argv[0]) hold ROS arguments that belong after ``--ros-args``; else None."""
    found: list[str] = []
    i = 0
    while i < len(plain):
        if plain[i] in _ROS_FLAGS:
            found += plain[i:i + 2]
            i += 2
        else:
            i += 1
    if not found:
        return None
    given = " ".join(found)
    return (f"unrecognized arguments: {given} (ROS arguments go after --ros-args: "
            f"--ros-args {given})")


def params_file_text(path: str, detail: str, prog: str = "") -> str:
    """What is wrong with params file ``path`` (rcl's ``detail``) and what it must be."""
    stem, node = _NODE_FILES.get(prog, ("player", "/psp/player_3"))
    example = f"config/nodes/{stem}.yaml"
    file = Path(path)
    if not file.exists():
        return f"params file {path}: no such file (check the path; {example} is an example)"
    if not file.is_file() or not os.access(file, os.R_OK):
        return f"params file {path}: not a readable file"
    detail = detail.strip().rstrip(".")
    detail = detail[:1].lower() + detail[1:]
    return (f"params file {path}: {detail}; expected the node name ('/**:' for every node, "
            f"or e.g. '{node}:'), under it 'ros__parameters:', under that the parameters, "
            f"as in {example} and the launcher's RUN_DIR/NAME.yaml")


# rcl's "Couldn't parse ..." for one flag and its value: (pattern, what was expected).
_RULE_ERRORS = (
    (r"Couldn't parse parameter override rule: '(\S+) (.*)'\.",
     "NAME:=VALUE with a YAML value, e.g. -p unum:=7 or -p left_unums:=[1,2]"),
    (r"Couldn't parse remap rule: '(\S+) (.*)'\.", "FROM:=TO, e.g. -r __ns:=/other"),
    (r"Couldn't parse log level: '(\S+) (.*)'\.",
     "debug, info, warn, error or fatal (or NAME:=LEVEL)"),
)


def ros_args_error_text(exc: BaseException, prog: str = "") -> str:
    """rcl's error about the ROS arguments as one line saying what to do next: without
    its C source locations, the params file named with what it must look like."""
    if type(exc).__name__ == "UnknownROSArgsError":  # str(exc) is the list of them
        unknown = " ".join(re.findall(r"'([^']*)'", str(exc))) or str(exc)
        return f"unknown ROS arguments after --ros-args: {unknown} ({_ROS_ARGS_HELP})"
    text = _RCL_PREFIX.sub("", _C_LOCATION.sub("", " ".join(str(exc).split())))
    m = re.match(r"Couldn't parse params file: '--params-file (.*)'\. Error: (.*)$", text)
    if m:
        return params_file_text(m.group(1), m.group(2), prog)
    for pattern, expected in _RULE_ERRORS:
        m = re.match(pattern, text)
        if m:
            return f"{m.group(1)} {m.group(2)}: expected {expected}"
    m = re.match(r"Couldn't parse trailing (?:(\S+) flag|log level flag)", text)
    if m:
        flag = m.group(1) or "--log-level"
        return (f"{flag} needs a value after it: --ros-args "
                f"{_EXAMPLES.get(flag, flag + ' VALUE')}")
    return text or type(exc).__name__


def stop_on_signals(nodes: Sequence[PspNode], grace_s: float = STOP_GRACE_S) -> None:
    """On SIGINT or SIGTERM (Ctrl-C, the launcher stopping, the launcher's death), end
    every node as if it had finished: the callback that is running completes, the spin
    returns within a slice, and ``run_nodes`` shuts the nodes down in order.

    A stop must end the process even when that order never completes (a middleware
    teardown that hangs, with no launcher left to escalate after it was killed): a
    process still alive ``grace_s`` after the first signal ends by SIGALRM's default
    action, which needs no Python code to run, and a second Ctrl-C (SIGINT) ends it at
    once, as users expect. A SIGTERM after the SIGINT (the launcher's escalation,
    5 s later, before its SIGKILL 3 s after that) leaves the teardown running.
    """
    stopping = False

    def finish_all(signum: int, frame: object) -> None:
        nonlocal stopping
        if stopping:
            if signum == signal.SIGINT:
                os._exit(128 + signum)
            return
        stopping = True
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.setitimer(signal.ITIMER_REAL, grace_s)
        for node in nodes:
            node.finish(EXIT_OK)

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, finish_all)


def params_file_sections(data: object) -> list[str]:
    """The node names a params file's sections are for, as rcl reads them: nested
    mappings down to ``ros__parameters`` joined by ``/`` (``psp: {referee: ...}`` is
    ``/psp/referee``), a leading ``/`` added where it is missing."""
    return list(section_parameters(data))


def section_parameters(data: object) -> dict[str, dict[str, Any]]:
    """A params file's sections (named as ``params_file_sections`` names them), each
    with its ``ros__parameters`` mapping (a dotted name still nested)."""
    found: dict[str, dict[str, Any]] = {}

    def walk(node: object, path: list[str]) -> None:
        if not isinstance(node, dict):
            return
        for key, value in node.items():
            if key == "ros__parameters":
                name = "/" + "/".join(p.strip("/") for p in path if p.strip("/"))
                found.setdefault(name, {}).update(value if isinstance(value, dict) else {})
            else:
                walk(value, [*path, str(key)])

    walk(data, [])
    return found


def section_matches(section: str, node: str) -> bool:
    """Whether rcl applies params-file section ``section`` to the node of fully qualified
    name ``node``: ``**`` stands for any part of the name, ``*`` for one token."""
    pattern = re.escape(section).replace(r"\*\*", ".*").replace(r"\*", "[^/]*")
    return re.fullmatch(pattern, node) is not None


def params_files(argv: Sequence[str]) -> list[tuple[str, dict[str, dict[str, Any]]]]:
    """The ``--params-file`` files of ``argv``'s ROS arguments that can be read, each
    with its sections' parameters (``section_parameters``)."""
    out = []
    for path in ros_arg_values(argv, ("--params-file",)):
        try:
            with open(path, encoding="utf-8") as f:
                data = yaml.safe_load(f)
        except (OSError, yaml.YAMLError):
            continue  # rcl read it already (or refuses it with its own message)
        out.append((path, section_parameters(data)))
    return out


_PLAYER_NAME = re.compile(r"player_(\d+)")
# How each node program is started as another player: its option giving the unum.
_UNUM_OPTION = {"psp-ros-player": "--unum", "psp-ros-players": "--unums"}


def _split_name(name: str) -> tuple[str, str]:
    """``/psp/player_3`` as (``/psp``, ``player_3``); ``/referee`` as (``/``, ``referee``)."""
    ns, _, base = name.rpartition("/")
    return ns or "/", base


def _start_hint(sections: Sequence[str], node_names: Sequence[str], prog: str) -> str:
    """How to start the node a file's section names, when it is a node like these under
    another namespace or another player: ``start the node it is for, /m2/player_3
    (--unum 3 --ros-args -r __ns:=/m2), or ``; empty when no section is such a node."""
    for section in sections:
        if "*" in section:
            continue
        s_ns, s_base = _split_name(section)
        for node in node_names:
            n_ns, n_base = _split_name(node)
            s_player, n_player = _PLAYER_NAME.fullmatch(s_base), _PLAYER_NAME.fullmatch(n_base)
            how = []
            if s_base != n_base:
                if s_player is None or n_player is None:
                    continue
                if prog in _UNUM_OPTION:
                    how.append(f"{_UNUM_OPTION[prog]} {s_player.group(1)}")
            if s_ns != n_ns:
                how.append(f"--ros-args -r __ns:={s_ns}")
            shown = f" ({' '.join(how)})" if how else ""
            return f"start the node it is for, {section}{shown}, or "
    return ""


def params_file_problems(argv: Sequence[str], node_names: Sequence[str],
                         prog: str = "") -> list[str]:
    """One problem per ``--params-file`` of ``argv`` that has no section for any of
    ``node_names`` (fully qualified): rcl would apply none of it, silently, and the node
    run on its defaults (as player 1 of the non-planning team, say), so it is refused.
    A file for the same kind of node elsewhere (``/m2/referee``, ``/psp/player_3``) says
    how to start that one (``prog``'s option, ``-r __ns:=``)."""
    problems = []
    for path, parameters in params_files(argv):
        sections = list(parameters)
        if not sections or any(section_matches(s, n) for s in sections for n in node_names):
            continue
        problems.append(
            f"params file {path} has no section for {', '.join(node_names)} (its sections: "
            f"{', '.join(sections)}), so none of it applies: "
            f"{_start_hint(sections, node_names, prog)}name the node "
            f"('{node_names[0]}:') or use '/**:' for every node")
    return problems


def run_nodes(prog: str, build: Callable[[], Sequence[PspNode]],
              args: Sequence[str] | None = None) -> int:
    """Init rclpy, build the nodes, spin until all are done; the process's exit code.

    ``args`` has been through ``run_node_program``, which refused bad ROS arguments
    before rcl could log its own, C-located, error."""
    die_with_parent()
    apply_scheduling()
    argv = list(sys.argv if args is None else args)
    use_default_transport()
    problem = domain_id_problem()
    if problem:
        print(f"{prog}: error: {problem}", file=sys.stderr)
        return EXIT_CONFIG
    try:
        # Our own SIGINT/SIGTERM handling (below): rclpy's raises KeyboardInterrupt in
        # whatever callback is running, which rclpy then logs as a FATAL error with a
        # stack, and shuts the context down under the nodes before they have written
        # their summaries.
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # rclpy raises RCLError (checked before: should not happen)
        print(f"{prog}: error: {ros_args_error_text(exc, prog)}", file=sys.stderr)
        return EXIT_CONFIG
    # From here on the process has a DDS participant to tear down: a stop while the
    # nodes are built (quiet_early_stops would exit at once) waits for them, then
    # goes the normal way.
    asked: list[int] = []

    def stop_when_built(signum: int, frame: object) -> None:
        asked.append(signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, stop_when_built)
    nodes: list[PspNode] = []
    executor = None
    code = EXIT_OK
    try:
        try:
            nodes = list(build())
        except (NodeConfigError, ConfigError, ParameterException, ValueError) as exc:
            print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_CONFIG
        if nodes:
            names = [n.get_fully_qualified_name() for n in nodes]
            problems = params_file_problems(argv, names, prog)
            for problem in problems:
                print(f"{prog}: error: {problem}", file=sys.stderr)
            if problems:
                return EXIT_CONFIG
        executor = make_executor()
        for node in nodes:
            executor.add_node(node)
        stop_on_signals(nodes)
        if asked:
            os.kill(os.getpid(), asked[0])  # to stop_on_signals' handler, as if it came now
        for node in nodes:
            spin_until(executor, node.done)
        code = max((n.exit_code for n in nodes), default=EXIT_OK)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = EXIT_OK
    finally:
        with contextlib.suppress(Exception):
            flush_publishers(nodes, flush_seconds())
        for node in nodes:  # best effort at teardown: one failure must not skip the rest
            with contextlib.suppress(Exception):
                if getattr(node, "bad_states", 0):
                    node.get_logger().warning(f"{node.bad_states} bad world states dropped "
                                              f"in all")
            with contextlib.suppress(Exception):
                node.on_shutdown()
        # What the nodes leave (summary, final status, policy) is written: the rest is
        # the middleware's teardown, which once hung a player process in a loaded CI run.
        with teardown_guard(prog, lambda: code):
            for node in nodes:
                with contextlib.suppress(Exception):
                    node.destroy_node()
            if executor is not None:
                with contextlib.suppress(Exception):
                    executor.shutdown()
            rclpy.try_shutdown()
    return code


@contextlib.contextmanager
def teardown_guard(prog: str, code: Callable[[], int],
                   seconds: float = TEARDOWN_S) -> Iterator[None]:
    """Around a teardown: end the process with ``code()`` if it has not returned within
    ``seconds`` (saying so on stderr); if even that cannot run (the hang holds the
    GIL), faulthandler prints every thread's stack and exits 1, ``seconds`` later."""
    def give_up() -> None:
        sys.stderr.write(f"{prog}: {TEARDOWN_CUT} after {seconds:g} s: exiting without "
                         f"it\n")
        sys.stderr.flush()
        os._exit(code())

    timer = threading.Timer(seconds, give_up)
    timer.daemon = True
    timer.start()
    faulthandler.dump_traceback_later(2 * seconds, exit=True)
    try:
        yield
    finally:
        timer.cancel()
        faulthandler.cancel_dump_traceback_later()


def flush_seconds() -> float:
    """How long a node process waits at its end for its readers' acknowledgements:
    FLUSH_S, or RECORDING_FLUSH_S when a recorder reads the match (``launch --record``
    sets PSP_ROS_WRITER_DEPTH). A recorder that has fallen behind a fast match needs
    the time: in a CI run (the suite alone) one still lacked the players' last 380
    cycles when their writers died after 1 s. Readers that keep up acknowledge at once,
    so the wait costs nothing then; within the launcher's 5 s from SIGINT to SIGTERM."""
    from psp_ros.ros.qos import WRITER_DEPTH_ENV

    return RECORDING_FLUSH_S if os.environ.get(WRITER_DEPTH_ENV) else FLUSH_S


def flush_publishers(nodes: Sequence[PspNode], seconds: float = FLUSH_S) -> None:
    """Wait, ``seconds`` at most in all, until every reliable reader has acknowledged
    what ``nodes`` published. A node's writers die with it, and with
    them what a reader that lags has not taken yet: a recorder behind a loaded match
    lost the last 160 cycles of commands when the players exited at TIME_OVER, while
    the referee, which lingers, lost nothing. Readers that keep up acknowledge at once."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + seconds
    for node in nodes:
        for pub in list(node.publishers):
            left = deadline - time.monotonic()
            if left <= 0:
                return
            pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text or type(exc).__name__
