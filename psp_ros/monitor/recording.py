"""A recorded match (a bag of ``psp-ros bag record`` or ``launch --record``), played in
the monitor page: play, pause, speed 0.5x to 50x, and a seek to any cycle.

The world states are read once, as the CDR bytes the bag holds (decoded per frame);
the players' PlanStatus messages too, so the page shows the learners as they were at
the cycle on screen. Playback runs on the wall clock: at speed 1, ten cycles a second,
as the match was played in simulated time.
"""

from __future__ import annotations

import bisect
import time
from pathlib import Path
from typing import Any

from psp_ros.monitor.frames import frame, state_record, status_record
from psp_ros.sim.state import CYCLES_PER_SECOND

SPEEDS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)
WORLD_STATE_TYPE = "psp_ros_msgs/msg/WorldState"
PLAN_STATUS_TYPE = "psp_ros_msgs/msg/PlanStatus"


class NotARecording(ValueError):
    """A folder that is no bag, or a bag without world states: the one-line reason."""


class NoWorldStates(NotARecording):
    """A bag, but without a world state to show (nothing found: exit 1, not 2)."""


class RecordingFeed:
    """The bag at ``path``, ready to play; ``snapshot()`` is the page's next frame."""

    def __init__(self, path: Path) -> None:
        from psp_ros.ros.codec import world_state_from_serialized

        self.path = path
        raw_states, statuses, self.topic = _read(path)
        by_cycle: dict[int, bytes] = {}
        for data in raw_states:
            try:
                by_cycle[world_state_from_serialized(data).cycle] = data  # the last one
            except ValueError:
                continue  # recorded as it came off the wire: not every message decodes
        if not by_cycle:
            raise NoWorldStates(f"{path}: the bag holds no world state that decodes "
                                f"({self.topic or 'no psp_ros_msgs/msg/WorldState topic'})")
        self.cycles = sorted(by_cycle)
        self._states = [by_cycle[c] for c in self.cycles]
        self._statuses = sorted(statuses, key=lambda s: s.cycle)
        self._status_cycles = [s.cycle for s in self._statuses]
        self.speed = 1.0
        self.playing = True
        self._at = 0.0  # index into self.cycles, fractional while playing
        self._since = time.monotonic()

    # --- the page's controls -----------------------------------------------------------
    def control(self, msg: dict[str, Any]) -> None:
        """``{"cmd": "play"|"pause"}``, ``{"cmd": "speed", "value": S}``, ``{"cmd":
        "seek", "cycle": C}``; anything else is ignored (a page is not trusted)."""
        self._advance()
        cmd = msg.get("cmd")
        if cmd == "play":
            if self._index() >= len(self.cycles) - 1:
                self._at = 0.0  # at the end: play from the start again
            self.playing = True
        elif cmd == "pause":
            self.playing = False
        elif cmd == "speed":
            value = _number(msg.get("value"))
            if value is not None:
                self.speed = min(SPEEDS, key=lambda s: abs(s - value))
        elif cmd == "seek":
            cycle = _number(msg.get("cycle"))
            if cycle is not None:  # the first recorded cycle from there on
                self._at = float(min(len(self.cycles) - 1,
                                     bisect.bisect_left(self.cycles, cycle)))

    def _advance(self) -> None:
        now = time.monotonic()
        if self.playing:
            self._at += (now - self._since) * self.speed * CYCLES_PER_SECOND
            if self._at >= len(self.cycles) - 1:
                self._at = float(len(self.cycles) - 1)
                self.playing = False
        self._since = now

    def _index(self) -> int:
        return min(len(self.cycles) - 1, int(self._at))

    def snapshot(self) -> dict[str, Any]:
        from psp_ros.ros.codec import world_state_from_serialized
        from psp_ros.ros.status import StatusBoard

        self._advance()
        i = self._index()
        state = world_state_from_serialized(self._states[i])
        board = StatusBoard()
        for status in self._statuses[:bisect.bisect_right(self._status_cycles, state.cycle)]:
            board.add(status)
        at_end = i == len(self.cycles) - 1
        feed = "over" if at_end and not self.playing else \
            "playing" if self.playing else "paused"
        rate = self.speed * CYCLES_PER_SECOND if self.playing else 0.0
        return frame(state_record(state), feed, rate, status_record(board),
                     source="recording", topic=self.topic,
                     recording={"first": self.cycles[0], "last": self.cycles[-1],
                                "speed": self.speed, "speeds": list(SPEEDS),
                                "playing": self.playing, "bag": str(self.path)})

    def close(self) -> None:
        """Nothing to release: the bag was read whole."""


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if value == value and abs(value) != float("inf") else None


def _read(path: Path) -> tuple[list[bytes], list[Any], str]:
    """(world states as CDR bytes, PlanStatus as PlayerStatus, the world state topic)."""
    from psp_ros.ros.bagfile import BagError, open_bag
    from psp_ros.ros.status import PlayerStatus

    try:
        reader = open_bag(path)
    except BagError as exc:
        raise NotARecording(str(exc)) from None
    try:
        worlds = [c for c in reader.connections if c.msgtype == WORLD_STATE_TYPE]
        plans = [c for c in reader.connections if c.msgtype == PLAN_STATUS_TYPE]
        if not worlds:
            found = ", ".join(sorted(c.topic for c in reader.connections)) or "none"
            raise NoWorldStates(f"{path}: the bag has no {WORLD_STATE_TYPE} topic (its "
                                f"topics: {found})")
        topic = worlds[0].topic
        states = [bytes(raw) for _, _, raw in reader.messages(connections=worlds[:1])]
        statuses: list[Any] = []
        if plans:
            from psp_ros_msgs.msg import PlanStatus
            from rclpy.serialization import deserialize_message

            for _, _, raw in reader.messages(connections=plans):
                try:
                    statuses.append(PlayerStatus.from_msg(
                        deserialize_message(bytes(raw), PlanStatus)))
                except Exception:  # a message that does not decode: left out
                    continue
        return states, statuses, topic
    finally:
        reader.close()
