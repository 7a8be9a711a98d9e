"""The per-cycle physics of rcssserver's command model, compiled with numba.

physics.Physics orchestrates a cycle (random draws, pymunk, bookkeeping); these loops
do the arithmetic for 22 players, which as numpy expressions on arrays this small is
almost all per-call overhead. Every random number is drawn by the caller from the
physics stream and passed in, so the kernels are pure functions of their inputs.
Formulas (rcssserver, radians, m/cycle):

- turn:  heading += moment / (1 + inertia_moment * |v|)
- dash:  accel = |power| * dash_power_rate * dir_rate(direction), at most
  player_accel_max, along heading + direction (a negative power dashes backwards);
  dir_rate is 1 straight ahead, side_dash_rate at +-pi/2, back_dash_rate behind
- kick:  accel = power * kick_power_rate * (1 - 0.25 dir_diff / pi - 0.25 gap / margin),
  at most ball_accel_max, plus noise +-kick_rand * accel per axis; dir_diff is the angle
  between the body and the ball, gap the distance between their edges
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NONE, DASH, TURN, KICK = 0, 1, 2, 3


@njit(cache=True)
def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def sanitise(kind: np.ndarray, power: np.ndarray, direction: np.ndarray, min_power: float,
             max_power: float, max_moment: float, out_kind: np.ndarray,
             out_power: np.ndarray, out_direction: np.ndarray) -> tuple[int, int]:
    """Copy commands into the out arrays: NaN/inf or an unknown kind becomes NONE
    (rejected, counted unless it was NONE already), out-of-range values are clamped
    (counted once per command). Returns (rejected, clamped)."""
    rejected = clamped = 0
    for i in range(kind.shape[0]):
        k, pw, d = int(kind[i]), power[i], direction[i]
        if not (math.isfinite(pw) and math.isfinite(d)) or k < 0 or k > 3:
            if k != NONE:
                rejected += 1
            out_kind[i], out_power[i], out_direction[i] = NONE, 0.0, 0.0
            continue
        out_kind[i] = k
        lo = 0.0 if k == KICK else min_power
        bad = False
        if k in (DASH, KICK) and (pw < lo or pw > max_power):
            bad = True
            pw = min(max(pw, lo), max_power)
        if abs(d) > max_moment:
            bad = bad or k != NONE
            d = min(max(d, -max_moment), max_moment)
        if bad:
            clamped += 1
        out_power[i], out_direction[i] = pw, d
    return rejected, clamped


@njit(cache=True)
def turn_and_dash(kind: np.ndarray, power: np.ndarray, direction: np.ndarray,
                  vel: np.ndarray, heading: np.ndarray, inertia_moment: float,
                  dash_power_rate: float, back_dash_rate: float, side_dash_rate: float,
                  player_accel_max: float) -> None:
    """Apply every TURN and DASH in place (heading, vel)."""
    half_pi = 0.5 * math.pi
    for i in range(kind.shape[0]):
        k = kind[i]
        if k == TURN:
            speed = math.sqrt(vel[i, 0] ** 2 + vel[i, 1] ** 2)
            heading[i] = _wrap(heading[i] + direction[i] / (1.0 + inertia_moment * speed))
        elif k == DASH:
            d = direction[i]
            if power[i] < 0.0:
                d = _wrap(d + math.pi)
            a = abs(d)
            if a > half_pi:
                rate = back_dash_rate - (back_dash_rate - side_dash_rate) * (1.0 - (a - half_pi)
                                                                             / half_pi)
            else:
                rate = side_dash_rate + (1.0 - side_dash_rate) * (1.0 - a / half_pi)
            acc = min(abs(power[i]) * dash_power_rate * rate, player_accel_max)
            ang = heading[i] + d
            vel[i, 0] += acc * math.cos(ang)
            vel[i, 1] += acc * math.sin(ang)


@njit(cache=True)
def kick(kind: np.ndarray, power: np.ndarray, direction: np.ndarray, pos: np.ndarray,
         heading: np.ndarray, ball_pos: np.ndarray, ball_vel: np.ndarray, may_kick: np.ndarray,
         goalie: np.ndarray, noise: np.ndarray, player_size: float, ball_size: float,
         kickable_margin: float, goalie_margin: float, kick_power_rate: float,
         ball_accel_max: float, kick_rand: float, kicked: np.ndarray) -> int:
    """Apply every KICK of a player within reach who may kick (ball_vel in place); marks
    ``kicked`` and returns how many kicks were out of reach. noise: (22, 2) in [-1, 1]."""
    out_of_reach = 0
    for i in range(kind.shape[0]):
        kicked[i] = False
        if kind[i] != KICK:
            continue
        margin = goalie_margin if goalie[i] else kickable_margin
        dx, dy = ball_pos[0] - pos[i, 0], ball_pos[1] - pos[i, 1]
        dist = math.sqrt(dx * dx + dy * dy)
        if dist > player_size + margin + ball_size:
            out_of_reach += 1
            continue
        if not may_kick[i]:
            continue
        dir_diff = abs(_wrap(math.atan2(dy, dx) - heading[i]))
        gap = max(0.0, dist - player_size - ball_size)
        eff = kick_power_rate * (1.0 - 0.25 * dir_diff / math.pi
                                 - 0.25 * min(gap / margin, 1.0))
        acc = min(power[i] * eff, ball_accel_max)
        ang = heading[i] + direction[i]
        ball_vel[0] += acc * math.cos(ang) + kick_rand * acc * noise[i, 0]
        ball_vel[1] += acc * math.sin(ang) + kick_rand * acc * noise[i, 1]
        kicked[i] = True
    return out_of_reach


@njit(cache=True)
def before_motion(vel: np.ndarray, ball_vel: np.ndarray, player_noise: np.ndarray,
                  ball_noise: np.ndarray, player_speed_max: float, ball_speed_max: float,
                  player_rand: float, ball_rand: float) -> None:
    """Cap speeds, then add movement noise +-rand * |v| per axis (in place)."""
    for i in range(vel.shape[0]):
        s = math.sqrt(vel[i, 0] ** 2 + vel[i, 1] ** 2)
        if s > player_speed_max:
            vel[i, 0] *= player_speed_max / s
            vel[i, 1] *= player_speed_max / s
            s = player_speed_max
        vel[i, 0] += player_noise[i, 0] * player_rand * s
        vel[i, 1] += player_noise[i, 1] * player_rand * s
    s = math.sqrt(ball_vel[0] ** 2 + ball_vel[1] ** 2)
    if s > ball_speed_max:
        ball_vel[0] *= ball_speed_max / s
        ball_vel[1] *= ball_speed_max / s
        s = ball_speed_max
    ball_vel[0] += ball_noise[0] * ball_rand * s
    ball_vel[1] += ball_noise[1] * ball_rand * s


@njit(cache=True)
def after_motion(pos: np.ndarray, vel: np.ndarray, ball_pos: np.ndarray, ball_vel: np.ndarray,
                 ball_start: np.ndarray, posts: np.ndarray, ball_post_r: float,
                 player_post_r: float, restitution: float, player_decay: float,
                 ball_decay: float) -> None:
    """Ball/post bounce swept along the cycle's path, players pushed out of posts, decay."""
    mx, my = ball_pos[0] - ball_start[0], ball_pos[1] - ball_start[1]
    a = mx * mx + my * my
    if a > 1e-12:
        best, k = math.inf, -1
        for j in range(posts.shape[0]):
            rx, ry = ball_start[0] - posts[j, 0], ball_start[1] - posts[j, 1]
            b = rx * mx + ry * my
            c = rx * rx + ry * ry - ball_post_r * ball_post_r
            disc = b * b - a * c
            if disc >= 0.0:
                t = (-b - math.sqrt(disc)) / a
                if 0.0 <= t <= 1.0 and t < best:
                    best, k = t, j
        if k >= 0:
            hx, hy = ball_start[0] + best * mx, ball_start[1] + best * my
            nx, ny = hx - posts[k, 0], hy - posts[k, 1]
            n = math.sqrt(nx * nx + ny * ny)
            nx, ny = nx / n, ny / n
            dot = ball_vel[0] * nx + ball_vel[1] * ny
            vx = (ball_vel[0] - 2.0 * dot * nx) * restitution
            vy = (ball_vel[1] - 2.0 * dot * ny) * restitution
            ball_vel[0], ball_vel[1] = vx, vy
            ball_pos[0], ball_pos[1] = hx + (1.0 - best) * vx, hy + (1.0 - best) * vy
    for i in range(pos.shape[0]):
        for j in range(posts.shape[0]):
            dx, dy = pos[i, 0] - posts[j, 0], pos[i, 1] - posts[j, 1]
            d2 = dx * dx + dy * dy
            if d2 < player_post_r * player_post_r:
                d = math.sqrt(max(d2, 1e-12))
                pos[i, 0] = posts[j, 0] + dx / d * player_post_r
                pos[i, 1] = posts[j, 1] + dy / d * player_post_r
        vel[i, 0] *= player_decay
        vel[i, 1] *= player_decay
    ball_vel[0] *= ball_decay
    ball_vel[1] *= ball_decay
