"""What the monitor page draws, as JSON-ready dicts: no ROS here.

A frame is the newest world state (cycle, play mode, score, ball, 22 players with
positions and headings), the learners' status when the home team plans, the match's
speed in cycles per second of wall clock, and what the feed is doing (``state``):
``waiting`` (no match heard yet), ``playing``, ``paused`` (a recording), ``over``
(TIME_OVER) or ``gone`` (the referee went silent, or left the graph).
"""

from __future__ import annotations

import collections
import dataclasses
from collections.abc import Mapping
from typing import Any

from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import CYCLE_SECONDS, WorldState

RATE_WINDOW_S = 2.0  # cycles per second over the last this many wall-clock seconds


def pitch_record(pitch: Pitch) -> dict[str, float]:
    """The pitch's dimensions (metres), for the page to draw it to scale."""
    return {f.name: float(getattr(pitch, f.name)) for f in dataclasses.fields(pitch)}


def state_record(state: WorldState) -> dict[str, Any]:
    """One world state: cycle, simulated seconds, play mode, score, the ball, and every
    player as [side (0 left, 1 right), unum, x, y, heading], in the world frame."""
    players = [[0 if i < 11 else 1, i % 11 + 1, round(float(state.pos[i, 0]), 3),
                round(float(state.pos[i, 1]), 3), round(float(state.heading[i]), 4)]
               for i in range(len(state.pos))]
    return {"cycle": int(state.cycle), "time": round(state.cycle * CYCLE_SECONDS, 1),
            "play_mode": state.play_mode.name, "score": [int(s) for s in state.score],
            "ball": [round(float(state.ball_pos[0]), 3), round(float(state.ball_pos[1]), 3)],
            "players": players}


def status_record(board: Any) -> dict[str, Any] | None:
    """The planning team's learners (a psp_ros.ros.status.StatusBoard): the plan running
    now, its stage and who plays which role ("ROLE=UNUM"), theta, the decision index and
    whether the 11 agree; None before any status came (a team without plans)."""
    latest = board.latest
    if latest is None:
        return None
    agreement = board.agreement()
    return {"plan": latest.plan_name, "stage": latest.stage, "roles": list(latest.roles),
            "decision": latest.decision_index, "theta": [round(w, 4) for w in latest.theta],
            "agree": bool(agreement.agree), "agreement": agreement.text()}


class RateMeter:
    """Cycles per second of wall clock over the last RATE_WINDOW_S seconds."""

    def __init__(self, window: float = RATE_WINDOW_S) -> None:
        self.window = window
        self._seen: collections.deque[tuple[float, int]] = collections.deque()

    def add(self, now: float, cycle: int) -> None:
        if self._seen and cycle < self._seen[-1][1]:
            self._seen.clear()  # a new match (or a seek back): start again
        self._seen.append((now, cycle))
        while len(self._seen) > 2 and now - self._seen[0][0] > self.window:
            self._seen.popleft()

    def rate(self, now: float) -> float:
        if len(self._seen) < 2 or now - self._seen[-1][0] > self.window:
            return 0.0
        (t0, c0), (t1, c1) = self._seen[0], self._seen[-1]
        return (c1 - c0) / (t1 - t0) if t1 > t0 else 0.0


def frame(state: Mapping[str, Any] | None, feed_state: str, rate: float,
          status: Mapping[str, Any] | None, **extra: Any) -> dict[str, Any]:
    """The message the page gets: ``{"type": "frame", ...}``."""
    return {"type": "frame", "state": feed_state, "world": state,
            "cycles_per_second": round(rate, 1), "learners": status, **extra}
