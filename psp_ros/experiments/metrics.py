"""The paper's metric: goals per 100 s of simulated time, averaged over windows."""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

from psp_ros.sim.state import CYCLES_PER_SECOND


def goals_per_100s(goals: int, cycles: int) -> float:
    """Goals per 100 s of simulated time (0 for an empty interval)."""
    return 100.0 * goals / (cycles / CYCLES_PER_SECOND) if cycles else 0.0


@dataclass(slots=True)
class WindowedRate:
    """Goals per 100 s over consecutive windows (the paper: every 15 simulated minutes).

    Feed it every cycle's score; a window closes every ``window_cycles`` cycles and
    its rate is appended to ``rates`` (a last, partial window is left out).
    """

    window_cycles: int
    rates: list[float] = field(default_factory=list)
    _start_goals: int = 0
    _cycles: int = 0

    def __post_init__(self) -> None:
        if self.window_cycles <= 0:
            raise ValueError(f"window_cycles must be > 0, got {self.window_cycles}")

    def update(self, goals_so_far: int) -> float | None:
        """Count one cycle; returns the rate of the window that just closed, if any."""
        self._cycles += 1
        if self._cycles % self.window_cycles:
            return None
        rate = goals_per_100s(goals_so_far - self._start_goals, self.window_cycles)
        self._start_goals = goals_so_far
        self.rates.append(rate)
        return rate


def goals_in_windows(goal_cycles: list[int], edges: list[int]) -> list[int]:
    """Goals per window (edges[k], edges[k+1]]: a goal at cycle c (the referee's count
    after the step that scored it) belongs to the window that holds step c."""
    counts = [0] * (len(edges) - 1)
    for c in goal_cycles:
        k = bisect.bisect_left(edges, c) - 1
        if 0 <= k < len(counts):
            counts[k] += 1
    return counts


def rates_from_goals(goal_cycles: list[int], cycles: int, window_cycles: int) -> list[float]:
    """The rates ``WindowedRate`` gives for a match whose goals came at ``goal_cycles``.

    Window k covers cycles k*W+1 .. (k+1)*W; a last, partial window is left out, as in
    ``WindowedRate``.
    """
    if window_cycles <= 0:
        raise ValueError(f"window_cycles must be > 0, got {window_cycles}")
    edges = list(range(0, (cycles // window_cycles) * window_cycles + 1, window_cycles))
    return [goals_per_100s(g, window_cycles) for g in goals_in_windows(goal_cycles, edges)]
