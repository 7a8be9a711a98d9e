"""Ball and 22 player bodies in pymunk, with rcssserver's command model.

One fixed step per cycle (dt = 1 cycle; velocities in m/cycle):
commands -> accelerations and noise -> pymunk step (motion, player/ball contacts)
-> ball/post bounces -> velocity decay. State crosses into and out of pymunk
with ``pymunk.batch`` in one call each way, so a cycle costs a few C calls, not
one Python call per body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch

from psp_ros.sim.config import SimConfig
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, CommandKind, Commands

_FIELDS = pymunk.batch.BodyFields.POSITION | pymunk.batch.BodyFields.VELOCITY
# CommandKind values as plain ints: enum attribute look-ups are slow in per-cycle code.
_NONE, _DASH, _TURN, _KICK = (int(k) for k in CommandKind)


def wrap_angle(a: np.ndarray | float) -> np.ndarray | float:
    """Angle(s) into [-pi, pi)."""
    return np.mod(np.asarray(a) + np.pi, 2.0 * np.pi) - np.pi


@dataclass(slots=True)
class CommandStats:
    """Counts of commands the world did not take as sent (reported, never silent)."""

    rejected: int = 0  # NaN/inf values or an unknown kind: replaced by NONE
    clamped: int = 0  # a power or angle out of range: clamped into range
    kicks_out_of_reach: int = 0  # a kick with the ball not kickable: no effect

    def as_dict(self) -> dict[str, int]:
        return {"rejected": self.rejected, "clamped": self.clamped,
                "kicks_out_of_reach": self.kicks_out_of_reach}


class Physics:
    """The bodies and their motion. Rules (play modes, goals) live in the Referee."""

    def __init__(self, config: SimConfig, rng: np.random.Generator) -> None:
        self.cfg = config
        self.rng = rng
        p = config.physics
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        # Bodies are created in a fixed order: 22 players, then the ball. pymunk.batch
        # reports bodies in insertion order, which the assertion below pins down.
        self._bodies: list[pymunk.Body] = []
        for _ in range(N_PLAYERS):
            body = pymunk.Body(1.0, float("inf"))
            shape = pymunk.Circle(body, p.player_size)
            shape.elasticity = 0.1
            shape.friction = 0.0
            self.space.add(body, shape)
            self._bodies.append(body)
        ball = pymunk.Body(0.2, float("inf"))
        ball_shape = pymunk.Circle(ball, p.ball_size)
        ball_shape.elasticity = 0.1
        ball_shape.friction = 0.0
        self.space.add(ball, ball_shape)
        self._bodies.append(ball)
        # Posts are not pymunk bodies: pymunk.batch would then report the static body too,
        # and a fast ball would tunnel through a 6 cm post in one step. The ball's bounce is
        # swept analytically (_bounce_posts); players are pushed out of posts (_clear_posts).
        self.posts = config.pitch.post_positions()
        # One (23, 4) array holds [x, y, vx, vy] of the 22 players and the ball, in pymunk's
        # body order; pos, vel, ball_pos and ball_vel are views into it, so a step moves
        # the state into and out of pymunk with one copy each way.
        self._io = np.zeros((N_PLAYERS + 1, 4))
        self.pos = self._io[:N_PLAYERS, 0:2]
        self.vel = self._io[:N_PLAYERS, 2:4]
        self.ball_pos = self._io[N_PLAYERS, 0:2]
        self.ball_vel = self._io[N_PLAYERS, 2:4]
        self.heading = np.zeros(N_PLAYERS)
        self.stats = CommandStats()
        # Two batch buffers: _in wraps _io (pymunk reads it), _out is pymunk's own (it may
        # grow it); sharing one would let pymunk free numpy memory.
        self._in = pymunk.batch.Buffer()
        self._in.set_float_buf(self._io.reshape(-1))
        self._out = pymunk.batch.Buffer()
        self._check_body_order()

    def _check_body_order(self) -> None:
        ids = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(self.space, pymunk.batch.BodyFields.BODY_ID, ids)
        got = list(memoryview(ids.int_buf()).cast("P"))
        if got != [b.id for b in self._bodies]:
            raise RuntimeError("pymunk.batch body order differs from insertion order")

    # --- state in and out -------------------------------------------------------------
    def place(self, pos: np.ndarray, heading: np.ndarray, ball_pos: np.ndarray) -> None:
        """Teleport everything (restarts, scenarios); velocities become zero."""
        self.pos[:] = pos
        self.vel[:] = 0.0
        self.heading[:] = heading
        self.ball_pos[:] = ball_pos
        self.ball_vel[:] = 0.0

    def kickable_mask(self, goalie_in_area: np.ndarray) -> np.ndarray:
        """(22,) bool: who can kick the ball now."""
        p = self.cfg.physics
        reach = np.where(goalie_in_area, p.player_size + p.goalie_kickable_margin + p.ball_size,
                         p.kickable_distance)
        d = self.pos - self.ball_pos
        return (d[:, 0] ** 2 + d[:, 1] ** 2) <= reach**2

    # --- commands -------------------------------------------------------------------
    def sanitise(self, cmd: Commands) -> Commands:
        """Reject NaN/inf and unknown kinds (-> NONE), clamp out-of-range values; count both."""
        p = self.cfg.physics
        if self._all_valid(cmd):
            return cmd
        kind = cmd.kind.astype(np.int64, copy=True)
        power = np.array(cmd.power, dtype=float, copy=True)
        direction = np.array(cmd.direction, dtype=float, copy=True)
        bad = ~(np.isfinite(power) & np.isfinite(direction)) | (kind < 0) | (kind > 3)
        if bad.any():
            self.stats.rejected += int(np.count_nonzero(bad & (kind != _NONE)))
            kind[bad] = _NONE
            power[bad] = 0.0
            direction[bad] = 0.0
        lo = np.where(kind == _KICK, 0.0, p.min_power)
        active = kind != _NONE
        uses_power = (kind == _DASH) | (kind == _KICK)
        out = active & (
            (uses_power & ((power < lo) | (power > p.max_power)))
            | (np.abs(direction) > p.max_moment)
        )
        if out.any():
            self.stats.clamped += int(np.count_nonzero(out))
            np.clip(power, lo, p.max_power, out=power)
            np.clip(direction, -p.max_moment, p.max_moment, out=direction)
        return Commands(kind.astype(np.int8), power, direction)

    def _all_valid(self, cmd: Commands) -> bool:
        """Fast path: every value finite and in range (the common case, no copies)."""
        p = self.cfg.physics
        power, direction, kind = cmd.power, cmd.direction, cmd.kind
        return bool(
            kind.min() >= 0 and kind.max() <= 3
            and np.isfinite(power).all() and np.isfinite(direction).all()
            and power.min() >= p.min_power and power.max() <= p.max_power
            and np.abs(direction).max() <= p.max_moment
            and not ((kind == _KICK) & (power < 0.0)).any()
        )

    def apply(self, cmd: Commands, may_kick: np.ndarray, goalie_in_area: np.ndarray) -> np.ndarray:
        """Apply sanitised commands of all 22 players; returns the mask of effective kicks."""
        p = self.cfg.physics
        kind = cmd.kind
        # Turn: the moment is damped by the body's speed (inertia).
        turning = kind == _TURN
        if turning.any():
            speed = np.sqrt(self.vel[:, 0] ** 2 + self.vel[:, 1] ** 2)
            turn = cmd.direction / (1.0 + p.inertia_moment * speed)
            self.heading = np.where(turning, wrap_angle(self.heading + turn), self.heading)
        # Dash: acceleration along heading + direction, less efficient sideways/backwards.
        dashing = kind == _DASH
        if dashing.any():
            power = np.where(dashing, cmd.power, 0.0)
            if (power < 0.0).any() or cmd.direction[dashing].any():
                direction = np.where(power < 0.0, wrap_angle(cmd.direction + np.pi),
                                     cmd.direction)
                adir = np.abs(direction)
                dir_rate = np.where(
                    adir > np.pi / 2,
                    p.back_dash_rate - (p.back_dash_rate - p.side_dash_rate)
                    * (1 - (adir - np.pi / 2) / (np.pi / 2)),
                    p.side_dash_rate + (1 - p.side_dash_rate) * (1 - adir / (np.pi / 2)),
                )
            else:  # every dash straight ahead (the common case): full efficiency
                direction, dir_rate = 0.0, 1.0
            acc = np.abs(power) * p.dash_power_rate * dir_rate
            np.minimum(acc, p.player_accel_max, out=acc)
            ang = self.heading + direction
            self.vel[:, 0] += acc * np.cos(ang)
            self.vel[:, 1] += acc * np.sin(ang)
        # Kick: only when the ball is kickable and the rules allow this player to kick.
        kicking = kind == _KICK
        effective = np.zeros(N_PLAYERS, dtype=bool)
        if kicking.any():
            reach = self.kickable_mask(goalie_in_area)
            effective = kicking & reach & may_kick
            self.stats.kicks_out_of_reach += int(np.count_nonzero(kicking & ~reach))
            for i in np.flatnonzero(effective):
                self._kick(i, float(cmd.power[i]), float(cmd.direction[i]), goalie_in_area[i])
        return effective

    def _kick(self, i: int, power: float, direction: float, goalie: bool) -> None:
        p = self.cfg.physics
        d = self.ball_pos - self.pos[i]
        dist = float(np.hypot(d[0], d[1]))
        margin = p.goalie_kickable_margin if goalie else p.kickable_margin
        dir_diff = abs(float(wrap_angle(np.arctan2(d[1], d[0]) - self.heading[i])))
        gap = max(0.0, dist - p.player_size - p.ball_size)
        eff = p.kick_power_rate * (1.0 - 0.25 * dir_diff / np.pi - 0.25 * min(gap / margin, 1.0))
        acc = min(power * eff, p.ball_accel_max)
        ang = self.heading[i] + direction
        kick = acc * np.array([np.cos(ang), np.sin(ang)])
        if p.kick_rand > 0.0 and acc > 0.0:
            kick += self.rng.uniform(-p.kick_rand * acc, p.kick_rand * acc, 2)
        self.ball_vel += kick

    # --- one cycle of motion ----------------------------------------------------------
    def step(self) -> None:
        """Move everything by one cycle (after apply())."""
        p = self.cfg.physics
        _cap(self.vel, p.player_speed_max)
        _cap(self.ball_vel[None, :], p.ball_speed_max)
        if p.player_rand > 0.0:
            r = p.player_rand * np.hypot(self.vel[:, 0], self.vel[:, 1])
            self.vel += self.rng.uniform(-1.0, 1.0, (N_PLAYERS, 2)) * r[:, None]
        if p.ball_rand > 0.0:
            r = p.ball_rand * float(np.hypot(self.ball_vel[0], self.ball_vel[1]))
            self.ball_vel += self.rng.uniform(-r, r, 2)
        start_ball = self.ball_pos.copy()
        pymunk.batch.set_space_bodies(self.space, _FIELDS, self._in)
        self.space.step(1.0)
        self._out.clear()
        pymunk.batch.get_space_bodies(self.space, _FIELDS, self._out)
        self._io.reshape(-1)[:] = np.frombuffer(self._out.float_buf(), dtype=np.float64)
        self._bounce_posts(start_ball)
        self._clear_posts()
        self.vel *= p.player_decay
        self.ball_vel *= p.ball_decay

    def _bounce_posts(self, start: np.ndarray) -> None:
        """Reflect the ball off a goal post its path crossed during this cycle."""
        near = self.cfg.pitch.half_length - self.cfg.physics.ball_speed_max - 1.0
        if abs(start[0]) < near and abs(self.ball_pos[0]) < near:
            return
        move = self.ball_pos - start
        a = float(move @ move)
        if a < 1e-12:
            return
        r = self.cfg.physics.ball_size + self.cfg.pitch.post_radius
        rel = start - self.posts  # (4, 2)
        b = rel @ move
        c = np.einsum("ij,ij->i", rel, rel) - r * r
        disc = b * b - a * c
        t = np.where(disc >= 0.0, (-b - np.sqrt(np.maximum(disc, 0.0))) / a, np.inf)
        t = np.where((t >= 0.0) & (t <= 1.0), t, np.inf)
        k = int(np.argmin(t))
        if not np.isfinite(t[k]):
            return
        hit = start + t[k] * move
        normal = hit - self.posts[k]
        normal /= np.hypot(normal[0], normal[1])
        vel = self.ball_vel - 2.0 * (self.ball_vel @ normal) * normal
        vel *= self.cfg.physics.post_restitution
        self.ball_vel[:] = vel
        # The rest of the cycle's travel continues along the reflected direction.
        self.ball_pos[:] = hit + (1.0 - t[k]) * vel

    def _clear_posts(self) -> None:
        """Move any player overlapping a post back to touching distance."""
        r = self.cfg.physics.player_size + self.cfg.pitch.post_radius
        if np.abs(self.pos[:, 0]).max() < self.cfg.pitch.half_length - r:
            return
        for post in self.posts:
            d = self.pos - post
            d2 = d[:, 0] ** 2 + d[:, 1] ** 2
            inside = d2 < r * r
            if inside.any():
                n = np.sqrt(np.maximum(d2[inside], 1e-12))[:, None]
                self.pos[inside] = post + d[inside] / n * r

    # --- helpers for the referee ------------------------------------------------------
    def team_slice(self, side: int) -> slice:
        return slice(side * N_PER_TEAM, (side + 1) * N_PER_TEAM)


def _cap(v: np.ndarray, vmax: float) -> None:
    """Scale rows of ``v`` down to at most ``vmax`` in length, in place."""
    s2 = v[:, 0] ** 2 + v[:, 1] ** 2
    over = s2 > vmax * vmax
    if over.any():
        v[over] *= (vmax / np.sqrt(s2[over]))[:, None]
