"""RoboCup 2D pitch geometry (rcssserver defaults), in the world frame of state.py."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psp_ros.config import require


@dataclass(frozen=True, slots=True)
class Pitch:
    """Pitch dimensions in metres (rcssserver: field 105 x 68, goal 14.02 wide)."""

    # Length of the pitch along x (goal line to goal line).
    length: float = 105.0
    # Width of the pitch along y (touch line to touch line).
    width: float = 68.0
    # Distance between the inner sides of the two goal posts.
    goal_width: float = 14.02
    # Depth of the goal behind the goal line (the net; the ball is a goal once it crosses the line).
    goal_depth: float = 2.44
    # Radius of a goal post.
    post_radius: float = 0.06
    # Penalty area: depth from the goal line and width.
    penalty_area_length: float = 16.5
    penalty_area_width: float = 40.32
    # Goal area: depth from the goal line and width.
    goal_area_length: float = 5.5
    goal_area_width: float = 18.32
    # Radius of the centre circle; also the distance opponents keep at set pieces.
    centre_circle_radius: float = 9.15

    def __post_init__(self) -> None:
        require(self.length > 0 and self.width > 0, "pitch: length and width must be > 0")
        require(0 < self.goal_width < self.width, "pitch: goal_width must be in (0, width)")
        require(self.penalty_area_length < self.length / 2, "pitch: penalty area too long")

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    def post_positions(self) -> np.ndarray:
        """(4, 2): left goal lower/upper post, right goal lower/upper post (post centres)."""
        x, y = self.half_length, self.goal_width / 2 + self.post_radius
        return np.array([[-x, -y], [-x, y], [x, -y], [x, y]])

    def in_penalty_area(self, p: np.ndarray, right: bool) -> bool:
        """Whether point ``p`` lies in the right (+x) or left penalty area."""
        x = p[0] if right else -p[0]
        return bool(
            x >= self.half_length - self.penalty_area_length
            and x <= self.half_length
            and abs(p[1]) <= self.penalty_area_width / 2
        )
