"""The running match of this ROS domain and namespace, as the monitor sees it.

One hidden node (``_psp_ros_monitor_<pid>``) in the match's namespace, spun in a thread
of its own. It keeps the newest world state only, as the CDR bytes that came (decoded
when the page asks, at its frame rate, not at the match's hundreds of cycles a second),
and the players' PlanStatus. The world-state subscription is best effort with a queue
of 1: the referee's reliable writer does not wait for a best-effort reader, so an open
page cannot hold the match back however slow it is (``psp-ros monitor`` documents the
measurement).
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from typing import Any

from psp_ros.monitor.frames import RateMeter, frame, state_record, status_record

SILENT_S = 3.0  # no world state for this long: the match is gone (or paused by a wait)


class LiveFeed:
    """Follows the match under ``namespace``; ``snapshot()`` is the page's next frame."""

    def __init__(self, namespace: str) -> None:
        import rclpy
        from psp_ros_msgs.msg import PlanStatus, WorldState
        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions

        from psp_ros.ros import qos, topics
        from psp_ros.ros.runtime import make_executor, subscribe_with_sender
        from psp_ros.ros.status import PlayerStatus, StatusBoard
        from psp_ros.ros.transport import use_default_transport

        self.namespace = namespace
        self._lock = threading.Lock()
        self._latest: bytes | None = None
        self._heard_at = 0.0
        self._sender = b""  # the referee whose world states these are
        self._new_match = False
        self._rate = RateMeter()
        self._board = StatusBoard()
        self._last_cycle = -1
        self._over = False
        self._PlayerStatus = PlayerStatus
        use_default_transport(namespace=namespace)
        self._context = rclpy.Context()
        rclpy.init(context=self._context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f"_psp_ros_monitor_{os.getpid()}", namespace=namespace,
                                      context=self._context, start_parameter_services=False)
        newest = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                            reliability=ReliabilityPolicy.BEST_EFFORT)
        subscribe_with_sender(self.node, WorldState, topics.WORLD_STATE, self._on_state,
                              newest)
        for unum in range(1, 12):
            self.node.create_subscription(PlanStatus, topics.player_status(unum),
                                          self._on_status, qos.STATUS_SUB_QOS)
        self.topic = self.node.resolve_topic_name(topics.WORLD_STATE)
        self._executor = make_executor(context=self._context)
        self._executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, name="monitor-ros", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.task import Future

        from psp_ros.ros.runtime import spin_until

        while not self._stop.is_set():
            with contextlib.suppress(Exception):
                spin_until(self._executor, Future(), 0.2)

    def _on_state(self, data: bytes, gid: bytes) -> None:
        with self._lock:
            if gid != self._sender:  # another referee: a new match (or a restarted one)
                self._sender, self._new_match = gid, True
            self._latest = data
            self._heard_at = time.monotonic()

    def _on_status(self, msg: Any) -> None:
        with self._lock:
            self._board.add(self._PlayerStatus.from_msg(msg))

    def snapshot(self) -> dict[str, Any]:
        from psp_ros.ros.codec import world_state_from_serialized
        from psp_ros.ros.status import StatusBoard
        from psp_ros.sim.state import PlayMode

        now = time.monotonic()
        with self._lock:
            data, heard_at = self._latest, self._heard_at
        if data is None:
            return frame(None, "waiting", 0.0, None, source="live", topic=self.topic)
        try:
            state = world_state_from_serialized(data)
        except ValueError:
            return frame(None, "waiting", 0.0, None, source="live", topic=self.topic)
        with self._lock:
            # A new referee, or the cycle gone back: a new match. Forget the old one.
            if self._new_match or state.cycle < self._last_cycle:
                self._new_match = False
                self._board = StatusBoard()
                self._over = False
            self._last_cycle = state.cycle
            learners = status_record(self._board)
        self._rate.add(heard_at, state.cycle)
        if state.play_mode == PlayMode.TIME_OVER:
            self._over = True
        feed = "over" if self._over else "gone" if now - heard_at > SILENT_S else "playing"
        return frame(state_record(state), feed, self._rate.rate(now), learners,
                     source="live", topic=self.topic)

    def close(self) -> None:
        import rclpy

        self._stop.set()
        self._thread.join(timeout=5.0)
        with contextlib.suppress(Exception):
            self._executor.shutdown()
        with contextlib.suppress(Exception):
            self.node.destroy_node()
        rclpy.try_shutdown(context=self._context)
