"""Orders: what a team brain decided for one cycle, before it becomes commands."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psp_ros.sim.state import Commands
from psp_ros.skills.core import TeamView, go_to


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
            go_to(view, np.array([i]), self.targets[i:i + 1], cmd,
                  power=self.power[i:i + 1], tolerance=self.tolerance[i:i + 1])
        return int(cmd.kind[i]), float(cmd.power[i]), float(cmd.direction[i])
