"""A player node: one uniform number of the left team, with its own brain.

    python -m psp_ros.ros.player_node --ros-args -p unum:=7 -p team:=non-planning -p seed:=1

On every world state it builds the domain state, asks its ``PlayerBrain`` for its
command and publishes it with the cycle it answers. Each cycle is answered once: a
republished cycle (the referee does that before kick-off) gets the same command
again without asking the brain, so the brain sees exactly the sequence of states the
headless match gives it. PlanStatus is published only when the brain reports one
and its decision index has changed (transient local, so a late subscriber gets the
last one). With ``final_status_dir`` set, the node writes its learner's final status
(theta also as ``float.hex``, the learner digest) to
``final_status_dir/final_status_player_N.json`` at TIME_OVER, or when it is stopped
before (then ``time_over`` is false); a learning team also leaves its legacy policy
then, ``policy_player_N.yaml`` (``psp-ros match --policy-in`` reads it).

``python -m psp_ros.ros.players_node`` hosts several of these nodes in one process.
"""

from __future__ import annotations

if __name__ == "__main__":  # before the imports below: a stop while they run is quiet
    from psp_ros.ros.boot import quiet_early_stops

    quiet_early_stops()

import argparse
import array
import functools
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from psp_ros_msgs.msg import PlanStatus, PlayerCommand

from psp_ros.ros import qos, topics
from psp_ros.ros.brain import PlayerBrain, make_player_brain
from psp_ros.ros.codec import player_command_to_serialized, sim_time
from psp_ros.ros.node_params import NodeConfigError, PlayerParams, params_help
from psp_ros.ros.params import declare_record
from psp_ros.ros.runtime import (
    LockstepResponder,
    node_parser,
    params_files,
    run_node_program,
    section_matches,
)
from psp_ros.ros.status import PlayerStatus, write_final_status
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.state import UNUMS, Side, WorldState
from psp_ros.teams.planning import PlanningStatus

PARAMS = PlayerParams.specs()  # names, defaults, ranges: psp_ros.ros.node_params


@functools.lru_cache(maxsize=8)
def sim_config(path: str) -> SimConfig:
    """The simulator config at ``path`` (empty: config/sim.yaml), loaded once per process.

    A SimConfig is frozen, so the player nodes of one process share one object; the
    skills then find the team view they need already built by the node before them
    (``TeamView.build``), which they would not for eleven equal copies.
    """
    return load_sim_config(path or None)


class PlayerNode(LockstepResponder):
    """World state in, this player's PlayerCommand (and PlanStatus) out.

    ``subscribe=False``: the node does not subscribe to the world state itself; a
    ``StateFanOut`` of its process feeds it (``players_node``).
    """

    def __init__(self, brain: PlayerBrain | None = None, subscribe: bool = True,
                 **kwargs: Any) -> None:
        unum = kwargs.pop("unum", None)
        name = topics.player_node(unum) if unum is not None else "player"
        if unum is not None:
            from rclpy.parameter import Parameter

            overrides = list(kwargs.pop("parameter_overrides", []))
            overrides.append(Parameter("unum", value=int(unum)))
            kwargs["parameter_overrides"] = overrides
        super().__init__(name, **kwargs)
        p = declare_record(self, PlayerParams)
        self.p = p
        self.unum = int(p.unum)
        if brain is None:
            if p.final_status_dir and not Path(p.final_status_dir).is_dir():
                raise NodeConfigError(f"parameter final_status_dir: no such folder "
                                      f"{p.final_status_dir!r}")
            if p.reset_trace and not p.policy_in:
                raise NodeConfigError("parameter reset_trace: needs policy_in (it keeps a "
                                      "saved policy's theta and restarts its trace)")
            if p.policy_in and not Path(p.policy_in).is_file():
                raise NodeConfigError(f"parameter policy_in: no such file {p.policy_in!r}")
            brain = make_player_brain(p.team, sim_config(p.sim_config),
                                      p.seed, self.unum, p.pool, p.learning,
                                      p.policy_in, p.reset_trace)
        self.brain = brain
        self._last_decision: Any = None
        self._pub = self.create_publisher(PlayerCommand, topics.player_command(self.unum),
                                          qos.COMMAND_PUB_QOS)
        self._pub_status = self.create_publisher(PlanStatus, topics.player_status(self.unum),
                                                 qos.STATUS_QOS)
        self._final_written = False
        self.respond_on(self._pub, p.exit_on_time_over, subscribe=subscribe)
        if p.checkpoint_dir:
            self.keep_checkpoints(p.checkpoint_dir, p.checkpoint_every, self.fingerprint())
        self.get_logger().info(f"player {self.unum} ready ({p.team})")

    def fingerprint(self) -> str:
        """What this player's checkpoints must have been saved with."""
        p = self.p
        return (f"player {self.unum} team {p.team} seed {p.seed} pool {p.pool!r} learning "
                f"{p.learning!r} policy {p.policy_in!r} reset_trace {p.reset_trace} sim "
                f"{p.sim_config!r}")

    def save_state(self) -> bytes:
        return self.brain.save_state()

    def load_state(self, data: bytes) -> None:
        self.brain.load_state(data)
        self._last_decision = None  # the next answer publishes the status again

    def answer(self, state: WorldState) -> bytes:
        """This player's PlayerCommand for ``state``, as ready CDR bytes (the same message
        as ``player_command_to_msg`` would give, tested; ``publish`` takes bytes)."""
        kind, power, direction = self.brain.act(state)
        index = self.brain.decision_index()  # None: the brain has no status to publish
        if index is not None and index != self._last_decision and not self.replaying:
            self._last_decision = index
            self._pub_status.publish(self._status_msg(state.cycle, self.brain.status()))
        return player_command_to_serialized(state.cycle, Side.LEFT, self.unum, kind, power,
                                            direction)

    def on_time_over(self, cycle: int) -> None:
        self.write_final_status(cycle, time_over=True)

    def write_final_status(self, cycle: int, time_over: bool) -> None:
        """The learner's status at the end, and a learning team's policy, to
        ``final_status_dir`` (once; if asked)."""
        folder = self.p.final_status_dir
        if self._final_written or not folder:
            return
        status = self.brain.status()
        if status is None:
            return
        self._final_written = True
        write_final_status(folder, PlayerStatus.from_planning(self.unum, cycle, status,
                                                              time_over=time_over))
        self.brain.save_policy(str(policy_path(folder, self.unum)))

    def on_shutdown(self) -> None:
        # Stopped before TIME_OVER (Ctrl-C, realtime): still leave the last status, and
        # the policy learned so far (a long learning run stopped by hand keeps it).
        self.write_final_status(max(self.last_cycle, 0), time_over=False)

    def _status_msg(self, cycle: int, status: PlanningStatus) -> PlanStatus:
        m = PlanStatus()
        m.header.stamp.sec, m.header.stamp.nanosec = sim_time(cycle)
        m.side = int(Side.LEFT)
        m.unum = self.unum
        m.decision_index = status.decision_index
        m.plan_id = status.plan_id
        m.plan_name = status.plan_name
        m.stage = status.stage
        m.theta = array.array("d", status.theta)
        m.roles = list(status.roles)
        m.digest = status.digest
        return m


def policy_path(folder: str | Path, unum: int) -> Path:
    """Where player ``unum`` leaves its learned policy (at TIME_OVER, or when stopped)."""
    return Path(folder) / f"policy_player_{unum}.yaml"


def unum_from_parameters(argv: Sequence[str]) -> int | None:
    """The ``unum`` the process's ROS arguments ``argv`` give, if an int: a ``-p``, a
    params-file section every node reads (``/**:``), else the one player section of its
    namespace in the params files (``unum_from_sections``), else the parameter's default.

    A node's name cannot change once it exists, so a short-lived probe node reads the
    parameter overrides first: the player node is then named ``player_N``, as it is
    under ``players_node``, not ``player`` in all 11 processes. The probe is no player,
    so a section named for one (``psp-ros param dump player_3`` writes
    ``/psp/player_3:``) does not reach it; the section's name gives the unum then.
    Anything but an integer is left for the player node's own declaration to refuse
    with its usual message.
    """
    import rclpy

    probe = rclpy.create_node("_player_probe", namespace=topics.NAMESPACE, enable_rosout=False,
                              start_parameter_services=False)
    try:
        given = probe._parameter_overrides.get("unum")
        namespace = probe.get_namespace()  # /psp, or what -r __ns:= makes it
    finally:
        probe.destroy_node()
    if given is None:
        named = unum_from_sections(params_files(argv), namespace)
        # not given: the parameter's default, which names the node too
        return named if named is not None else PlayerParams.spec("unum").default
    value = given.value
    return value if isinstance(value, int) and not isinstance(value, bool) else None


def unum_from_sections(files: Sequence[tuple[str, Mapping[str, Mapping[str, Any]]]],
                       namespace: str) -> int | None:
    """The uniform number N of the one player the params ``files`` (``params_files``)
    have a section for in ``namespace`` (``NS/player_N``, or a pattern only that player
    matches); None when they name none. NodeConfigError when they name several (which
    one is meant?), or when the section's own ``unum`` says another number."""
    found: dict[int, tuple[str, str, Any]] = {}  # unum: (file, section, its unum)
    prefix = namespace.rstrip("/")
    for path, sections in files:
        for section, values in sections.items():
            matched = [u for u in UNUMS
                       if section_matches(section, f"{prefix}/{topics.player_node(u)}")]
            if len(matched) == 1:
                found.setdefault(matched[0], (path, section, values.get("unum")))
    if not found:
        return None
    if len(found) > 1:
        raise NodeConfigError(
            f"the params files have sections for {len(found)} players in {namespace} "
            f"({', '.join(found[u][1] for u in sorted(found))}): say which this node is "
            f"with --unum N")
    (unum, (path, section, own)), = found.items()
    if own is not None and own != unum:
        raise NodeConfigError(f"params file {path}: section {section} gives unum {own!r}: "
                              f"a player's section is named for its own unum")
    return unum


def main(args: list[str] | None = None) -> int:
    """``--unum N`` before ``--ros-args`` names the node at once (the launcher passes it);
    without it the ``unum`` parameter is read by a probe node (``unum_from_parameters``).
    Eleven processes creating and destroying probe nodes at the same moment hung Fast
    DDS 3.2.3's discovery twice in about 30 launches (a lock-order deadlock between its
    receive and event threads, eProsima/Fast-DDS#6502), so the launcher never relies on
    the probe."""
    parser = node_parser("psp-ros-player", __doc__.splitlines()[0],
                         params_help(PARAMS, "config/nodes/player.yaml"))
    parser.add_argument("--unum", type=int, default=None,
                        help="uniform number 1..11 (else: the unum parameter, else the "
                             "player its params file has a section for)")

    def check(opts: argparse.Namespace, argv: list[str]) -> str | None:
        if opts.unum is not None and not 1 <= opts.unum <= 11:
            return f"--unum must be in 1..11, got {opts.unum}"
        return None

    argv = list(sys.argv if args is None else args)

    def build(opts: argparse.Namespace) -> list[PlayerNode]:
        unum = opts.unum if opts.unum is not None else unum_from_parameters(argv)
        return [PlayerNode(unum=unum)]

    return run_node_program(parser, build, argv, check)


if __name__ == "__main__":
    sys.exit(main())
