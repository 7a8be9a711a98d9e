"""Concrete regions (rectangle, circle, triangle) with scalar and vectorised tests.

A compiled region expression yields one of these for the current state; constant
regions (named areas, literal rectangles) are built once at compile time.
``distance_many`` (0 inside) and ``centre`` serve ``(closest_to REGION)``.
"""

from __future__ import annotations

import numpy as np

_EPS = 1e-9


class RectShape:
    """Axis-aligned rectangle, boundary included; corners may be given in any order."""

    __slots__ = ("x_max", "x_min", "y_max", "y_min")

    def __init__(self, x1: float, y1: float, x2: float, y2: float) -> None:
        self.x_min, self.x_max = min(x1, x2), max(x1, x2)
        self.y_min, self.y_max = min(y1, y2), max(y1, y2)

    def contains(self, p: np.ndarray) -> bool:
        x, y = p[0], p[1]
        return bool(self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max)

    def contains_many(self, pts: np.ndarray) -> np.ndarray:
        x, y = pts[:, 0], pts[:, 1]
        return (x >= self.x_min) & (x <= self.x_max) & (y >= self.y_min) & (y <= self.y_max)

    def distance_many(self, pts: np.ndarray) -> np.ndarray:
        dx = np.maximum(np.maximum(self.x_min - pts[:, 0], pts[:, 0] - self.x_max), 0.0)
        dy = np.maximum(np.maximum(self.y_min - pts[:, 1], pts[:, 1] - self.y_max), 0.0)
        return np.hypot(dx, dy)

    @property
    def centre(self) -> np.ndarray:
        return np.array([(self.x_min + self.x_max) / 2, (self.y_min + self.y_max) / 2])

    def __repr__(self) -> str:
        return f"RectShape({self.x_min}, {self.y_min}, {self.x_max}, {self.y_max})"


class CircleShape:
    """Disc of radius ``radius`` (a negative radius contains nothing)."""

    __slots__ = ("c", "radius")

    def __init__(self, centre: np.ndarray, radius: float) -> None:
        self.c = np.asarray(centre, dtype=float)
        self.radius = float(radius)

    def contains(self, p: np.ndarray) -> bool:
        dx, dy = p[0] - self.c[0], p[1] - self.c[1]
        return bool(dx * dx + dy * dy <= self.radius * abs(self.radius))

    def contains_many(self, pts: np.ndarray) -> np.ndarray:
        d = pts - self.c
        return np.einsum("ij,ij->i", d, d) <= self.radius * abs(self.radius)

    def distance_many(self, pts: np.ndarray) -> np.ndarray:
        d = pts - self.c
        return np.maximum(np.sqrt(np.einsum("ij,ij->i", d, d)) - self.radius, 0.0)

    @property
    def centre(self) -> np.ndarray:
        return self.c

    def __repr__(self) -> str:
        return f"CircleShape({self.c.tolist()}, {self.radius})"


class TriShape:
    """Triangle with corners a, b, c in any orientation, boundary included.

    A degenerate (flat) triangle contains just the points on its edges.
    """

    __slots__ = ("corners", "flat")

    def __init__(self, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> None:
        self.corners = np.array([a, b, c], dtype=float)
        ab, ac = self.corners[1] - self.corners[0], self.corners[2] - self.corners[0]
        self.flat = abs(ab[0] * ac[1] - ab[1] * ac[0]) <= _EPS

    def contains(self, p: np.ndarray) -> bool:
        return bool(self.contains_many(np.asarray(p, dtype=float).reshape(1, 2))[0])

    def _inside(self, pts: np.ndarray) -> np.ndarray:
        a = self.corners
        nxt = a[[1, 2, 0]]
        edge = nxt - a  # (3, 2)
        rel = pts[:, None, :] - a[None, :, :]  # (n, 3, 2)
        cross = edge[None, :, 0] * rel[:, :, 1] - edge[None, :, 1] * rel[:, :, 0]
        return ~((cross < 0).any(axis=1) & (cross > 0).any(axis=1))

    def contains_many(self, pts: np.ndarray) -> np.ndarray:
        if self.flat:
            return self._edge_distance(pts) <= _EPS
        return self._inside(pts)

    def _edge_distance(self, pts: np.ndarray) -> np.ndarray:
        a = self.corners
        edge = a[[1, 2, 0]] - a  # (3, 2)
        length2 = np.maximum(np.einsum("ij,ij->i", edge, edge), _EPS)
        rel = pts[:, None, :] - a[None, :, :]  # (n, 3, 2)
        t = np.clip(np.einsum("nij,ij->ni", rel, edge) / length2, 0.0, 1.0)
        nearest = a[None, :, :] + t[:, :, None] * edge[None, :, :]
        gap = pts[:, None, :] - nearest
        return np.sqrt(np.einsum("nij,nij->ni", gap, gap)).min(axis=1)

    def distance_many(self, pts: np.ndarray) -> np.ndarray:
        distance = self._edge_distance(pts)
        if self.flat:
            return distance
        return np.where(self._inside(pts), 0.0, distance)

    @property
    def centre(self) -> np.ndarray:
        return self.corners.mean(axis=0)

    def __repr__(self) -> str:
        return f"TriShape({self.corners.tolist()})"


Shape = RectShape | CircleShape | TriShape
