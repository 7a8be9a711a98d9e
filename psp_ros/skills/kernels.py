"""The two per-cycle hot loops of every team brain, compiled with numba.

Both run for every team every cycle (twice per simulated cycle): the interception
prediction over 22 players x HORIZON future ball positions, and the turn-or-dash
decision of go_to for a whole team. As numpy expressions on such small arrays they
cost ~40 us each, almost all of it per-call overhead; as compiled loops a few us.
test/skills/test_kernels.py checks them against the numpy formulation. ``cache=True``
stores the machine code beside this file, so processes after the first start fast.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NONE, DASH, TURN = 0, 1, 2


@njit(cache=True)
def predict_reach(pos: np.ndarray, heading: np.ndarray, ball_pos: np.ndarray,
                  ball_vel: np.ndarray, factor: np.ndarray, half_x: float, half_y: float,
                  reach_margin: float, speed_max: float, cos_turn: float, kick_dist: float,
                  path: np.ndarray, reach: np.ndarray, kickable: np.ndarray) -> None:
    """Fill ``path`` (T+1, 2), ``reach`` (22,) and ``kickable`` (22,) in place.

    path[t]: the ball after t cycles of decay, clipped to the pitch (+1 m);
    reach[i]: the first t < T at which player i gets within reach of path[t], counting
    one cycle for a turn when the target is more than acos(cos_turn) off the body line
    and speed_max per cycle of running; T when never within the horizon.
    """
    horizon = factor.shape[0] - 1
    for t in range(horizon + 1):
        x = ball_pos[0] + factor[t] * ball_vel[0]
        y = ball_pos[1] + factor[t] * ball_vel[1]
        path[t, 0] = min(max(x, -half_x), half_x)
        path[t, 1] = min(max(y, -half_y), half_y)
    for i in range(pos.shape[0]):
        c, s = math.cos(heading[i]), math.sin(heading[i])
        px, py = pos[i, 0], pos[i, 1]
        reach[i] = horizon
        for t in range(horizon):
            dx, dy = path[t, 0] - px, path[t, 1] - py
            dist = math.sqrt(dx * dx + dy * dy)
            need = max(0.0, dist - reach_margin) / speed_max
            if dx * c + dy * s < cos_turn * dist:
                need += 1.0
            if need <= t:
                reach[i] = t
                break
        bx, by = ball_pos[0] - px, ball_pos[1] - py
        kickable[i] = bx * bx + by * by <= kick_dist * kick_dist


@njit(cache=True)
def turn_or_dash(idx: np.ndarray, targets: np.ndarray, power: np.ndarray,
                 tolerance: np.ndarray, pos: np.ndarray, vel: np.ndarray,
                 heading: np.ndarray, inertia_moment: float, max_moment: float,
                 kind: np.ndarray, out_power: np.ndarray, out_direction: np.ndarray) -> None:
    """go_to for players ``idx``: stop within tolerance, turn if > 0.35 rad off, else dash.

    The dash power falls with the remaining distance (25 + 60 m^-1), the turn moment is
    scaled up by the inertia the simulator will divide it by, then clipped.
    """
    for k in range(idx.shape[0]):
        i = idx[k]
        dx, dy = targets[k, 0] - pos[i, 0], targets[k, 1] - pos[i, 1]
        dist = math.sqrt(dx * dx + dy * dy)
        ang = math.atan2(dy, dx) - heading[i]
        ang = (ang + math.pi) % (2.0 * math.pi) - math.pi
        if dist <= tolerance[k]:
            kind[i], out_power[i], out_direction[i] = NONE, 0.0, 0.0
        elif abs(ang) > 0.35:
            gain = 1.0 + inertia_moment * math.sqrt(vel[i, 0] ** 2 + vel[i, 1] ** 2)
            kind[i], out_power[i] = TURN, 0.0
            out_direction[i] = min(max(ang * gain, -max_moment), max_moment)
        else:
            kind[i], out_power[i], out_direction[i] = DASH, min(power[k], 25.0 + 60.0 * dist), 0.0


@njit(cache=True)
def shift_formation(base: np.ndarray, shift: np.ndarray, ball_pos: np.ndarray,
                    lo: np.ndarray, hi: np.ndarray, keeper: int, out: np.ndarray) -> None:
    """out = base + shift * ball_pos (the keeper's row: base), clipped to [lo, hi] per axis.

    A team's formation targets every cycle; five numpy operations on an (11, 2) array
    cost ~7 us, the loop well under one. The same IEEE operations in the same order as
    the numpy expression (numba fuses no multiply-add without fastmath), so the
    targets are bit for bit those of ``np.minimum(np.maximum(base + shift * ball, lo), hi)``.
    """
    for i in range(base.shape[0]):
        for k in range(2):
            v = base[i, k] if i == keeper else base[i, k] + shift[k] * ball_pos[k]
            out[i, k] = min(max(v, lo[k]), hi[k])
