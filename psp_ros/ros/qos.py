"""Every QoS profile of the psp_ros graph, documented in one place.

- World state and commands: RELIABLE, KEEP_LAST, VOLATILE, small depth. Lockstep
  stepping means at most one world state and one command per player are in flight
  at a time, so a depth of a few cycles is ample; reliability matters because a lost
  world state would make a player's brain skip a cycle (its team brain may keep
  state between cycles), and a lost command would cost a lockstep time-out.
  VOLATILE, not TRANSIENT_LOCAL: a late joiner must not act on an old cycle.
  The *writers* of these topics keep a deeper history (``*_PUB_QOS``, depth 50), for
  speed only: Fast DDS piggybacks a heartbeat on every sample while a reliable writer's
  history is full, and every reader answers each heartbeat with an ACKNACK datagram.
  With depth 5 (acked samples leave a volatile writer's history) that was a heartbeat
  every ~5 samples; with 50, one every ~50. Readers keep depth 5; depth is not part of
  QoS compatibility. Loss recovery does not depend on it: a reliable reader holds back
  every sample after a lost one until the writer's next heartbeat lets it ask for the
  lost one again, and the lockstep topics' Fast DDS profiles make that heartbeat 20 ms
  instead of 3 s (config/dds/fastdds_profiles.xml, psp_ros/ros/transport.py). The
  profiles set only that timing; the QoS here is applied over them.
- ``/clock``: BEST_EFFORT, depth 1, like ``rclcpp::ClockQoS``; rclpy's TimeSource
  subscribes to it best effort (``use_sim_time``).
- ``/diagnostics``: the ROS default (RELIABLE, depth 10), as diagnostic aggregators expect.
- PlanStatus: RELIABLE, KEEP_LAST depth 1, TRANSIENT_LOCAL ("latched"): only the
  latest decision matters, and a late subscriber (``psp-ros team status``, a launcher
  status line started mid-match) gets each player's last status at once. Subscribe
  with ``STATUS_SUB_QOS`` (transient local too, a few deep so a burst is not dropped
  on the reader's side); a VOLATILE subscriber is compatible but gets no history.
- Launcher control (swap requests and results): RELIABLE, depth 10.
- ``/psp/markers``: RELIABLE, KEEP_LAST depth 1, VOLATILE: RViz's and Foxglove's marker
  subscribers are reliable (a best-effort writer would match neither), and a viewer
  wants the newest picture only; with one sample kept, a stalled viewer cannot hold
  the referee back.
"""

from __future__ import annotations

from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STATE_DEPTH = 5
COMMAND_DEPTH = 5
WRITER_DEPTH = 50  # the writers of the lockstep topics (see above)
# A recorded match (psp-ros launch --record) gives its nodes deeper lockstep writers
# through this variable: a recorder that falls behind a 50-sample history under load
# loses cycles, and a recording should rather slow the match than lose any.
WRITER_DEPTH_ENV = "PSP_ROS_WRITER_DEPTH"
RECORDING_WRITER_DEPTH = 2000


def writer_depth() -> int:
    """The lockstep writers' depth: WRITER_DEPTH, or a whole number 1..100000 in
    PSP_ROS_WRITER_DEPTH (anything else there is ignored)."""
    import os

    text = os.environ.get(WRITER_DEPTH_ENV, "")
    return int(text) if text.isdigit() and 1 <= int(text) <= 100_000 else WRITER_DEPTH


def _lockstep(depth: int) -> QoSProfile:
    """The lockstep topics' profile (see above), with a history of ``depth``."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


WORLD_STATE_QOS = _lockstep(STATE_DEPTH)
COMMAND_QOS = _lockstep(COMMAND_DEPTH)
WORLD_STATE_PUB_QOS = _lockstep(writer_depth())
COMMAND_PUB_QOS = _lockstep(writer_depth())
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE,
)
DIAGNOSTICS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
)
STATUS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
STATUS_SUB_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
CONTROL_QOS = DIAGNOSTICS_QOS
OPPONENT_EXPECTED_QOS = STATUS_QOS  # latched: a restarted referee hears the last swap
def matching_qos(publishers: list[Any], depth: int = 10) -> QoSProfile:
    """A reader's QoS that matches every one of these publishers (their endpoint
    infos): reliable unless one of them is best effort, transient local only if all of
    them are (the rules of ``ros2 topic echo`` and ``ros2 bag record``). Discovery does
    not announce depths: ``depth`` is the reader's own."""
    reliable = bool(publishers) and all(
        p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = bool(publishers) and all(
        p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


MARKERS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
)
