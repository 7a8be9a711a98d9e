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

from psp_ros.sim import kernels
from psp_ros.sim.config import SimConfig
from psp_ros.sim.state import N_PLAYERS, CommandKind, Commands

_FIELDS = pymunk.batch.BodyFields.POSITION | pymunk.batch.BodyFields.VELOCITY
# CommandKind values as plain ints: enum attribute look-ups are slow in per-cycle code.
_KICK = int(CommandKind.KICK)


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
        # Two batch buffers: _in wraps _io (pymunk reads it), _out is pymunk's own (it may
        # grow it); sharing one would let pymunk free numpy memory.
        self._io = np.zeros((N_PLAYERS + 1, 4))
        self._bind_io()
        self.heading = np.zeros(N_PLAYERS)
        self.stats = CommandStats()
        self._check_body_order()

    # --- pickling (experiment checkpoints) -------------------------------------------
    def __getstate__(self) -> dict:
        # cffi batch buffers cannot be pickled, and numpy would pickle the views into _io
        # as copies: keep the rest, rebuild those in __setstate__.
        state = self.__dict__.copy()
        for key in ("_in", "_out", "pos", "vel", "ball_pos", "ball_vel"):
            del state[key]
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._bind_io()

    def _bind_io(self) -> None:
        io = self._io
        self.pos = io[:N_PLAYERS, 0:2]
        self.vel = io[:N_PLAYERS, 2:4]
        self.ball_pos = io[N_PLAYERS, 0:2]
        self.ball_vel = io[N_PLAYERS, 2:4]
        self._in = pymunk.batch.Buffer()
        self._in.set_float_buf(io.reshape(-1))
        self._out = pymunk.batch.Buffer()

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

    # --- commands -------------------------------------------------------------------
    def sanitise(self, cmd: Commands) -> Commands:
        """Reject NaN/inf and unknown kinds (-> NONE), clamp out-of-range values; count both."""
        p = self.cfg.physics
        out = Commands(np.empty(len(cmd), np.int8), np.empty(len(cmd)), np.empty(len(cmd)))
        rejected, clamped = kernels.sanitise(
            cmd.kind, np.asarray(cmd.power, dtype=np.float64),
            np.asarray(cmd.direction, dtype=np.float64), p.min_power, p.max_power,
            p.max_moment, out.kind, out.power, out.direction)
        self.stats.rejected += rejected
        self.stats.clamped += clamped
        return out

    def apply(self, cmd: Commands, may_kick: np.ndarray, goalie_in_area: np.ndarray) -> np.ndarray:
        """Apply sanitised commands of all 22 players; returns the mask of effective kicks."""
        p = self.cfg.physics
        kernels.turn_and_dash(cmd.kind, cmd.power, cmd.direction, self.vel, self.heading,
                              p.inertia_moment, p.dash_power_rate, p.back_dash_rate,
                              p.side_dash_rate, p.player_accel_max)
        kicked = np.zeros(N_PLAYERS, dtype=np.bool_)
        if (cmd.kind == _KICK).any():
            noise = self.rng.uniform(-1.0, 1.0, (N_PLAYERS, 2))
            self.stats.kicks_out_of_reach += kernels.kick(
                cmd.kind, cmd.power, cmd.direction, self.pos, self.heading, self.ball_pos,
                self.ball_vel, may_kick, goalie_in_area, noise, p.player_size, p.ball_size,
                p.kickable_margin, p.goalie_kickable_margin, p.kick_power_rate,
                p.ball_accel_max, p.kick_rand, kicked)
        return kicked

    # --- one cycle of motion ----------------------------------------------------------
    def step(self) -> None:
        """Move everything by one cycle (after apply())."""
        p = self.cfg.physics
        noise = self.rng.uniform(-1.0, 1.0, (N_PLAYERS + 1, 2))
        kernels.before_motion(self.vel, self.ball_vel, noise[:N_PLAYERS], noise[N_PLAYERS],
                              p.player_speed_max, p.ball_speed_max, p.player_rand, p.ball_rand)
        start_ball = self.ball_pos.copy()
        pymunk.batch.set_space_bodies(self.space, _FIELDS, self._in)
        self.space.step(1.0)
        self._out.clear()
        pymunk.batch.get_space_bodies(self.space, _FIELDS, self._out)
        self._io.reshape(-1)[:] = np.frombuffer(self._out.float_buf(), dtype=np.float64)
        kernels.after_motion(self.pos, self.vel, self.ball_pos, self.ball_vel, start_ball,
                             self.posts, p.ball_size + self.cfg.pitch.post_radius,
                             p.player_size + self.cfg.pitch.post_radius, p.post_restitution,
                             p.player_decay, p.ball_decay)
