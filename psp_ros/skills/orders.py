"""Orders: what a team brain decided for one cycle, before it becomes commands."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psp_ros.sim.state import N_PER_TEAM, Commands
from psp_ros.skills.core import TeamView, go_to, go_to_rows


@dataclass(slots=True)
class Orders:
    """One cycle's orders for a team: commands written directly (kicks, turns) and, for
    every player still ``moving``, a point to go to. ``finish`` turns the go-to orders
    into commands with one vectorised go_to call for the whole team."""

    cmd: Commands
    targets: np.ndarray  # (11, 2)
    power: np.ndarray  # (11,)
    tolerance: np.ndarray  # (11,)
    moving: np.ndarray  # (11,) bool

    def go(self, i: int, target: np.ndarray, power: float = 100.0,
           tolerance: float = 0.0) -> None:
        self.targets[i] = target
        self.power[i] = power
        self.tolerance[i] = tolerance
        self.moving[i] = True

    def written(self, i: int) -> None:
        """Player i's command was written directly into ``cmd``."""
        self.moving[i] = False

    def finish(self, view: TeamView) -> Commands:
        idx = self.moving.nonzero()[0]
        go_to(view, idx, self.targets[idx], self.cmd, power=self.power[idx],
              tolerance=self.tolerance[idx])
        return self.cmd

    def finish_one(self, view: TeamView, i: int) -> tuple[int, float, float]:
        """Player i's command as ``finish`` would write it, without the other go-tos."""
        cmd = self.cmd
        if self.moving[i]:
            # Row i alone: its slices of the orders' arrays are already what the kernel
            # takes, so go_to's conversions would only repeat checks.
            go_to_rows(view, _ONE[i], self.targets[i:i + 1], self.power[i:i + 1],
                       self.tolerance[i:i + 1], cmd)
        return int(cmd.kind[i]), float(cmd.power[i]), float(cmd.direction[i])

    @classmethod
    def start(cls, targets: np.ndarray, power: float, tolerance: float) -> Orders:
        """Idle commands, and every player moving to ``targets`` (owned: written into)
        with the same dash power and tolerance."""
        p = np.empty(N_PER_TEAM)
        p.fill(power)
        t = np.empty(N_PER_TEAM)
        t.fill(tolerance)
        return cls(Commands.idle(), targets, p, t, _ALL_MOVING.copy())


_ONE = tuple(np.array([i], dtype=np.int64) for i in range(N_PER_TEAM))  # read, never written
_ALL_MOVING = np.ones(N_PER_TEAM, dtype=bool)
