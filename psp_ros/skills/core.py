"""The individual skills, on a team's own-frame view (team attacks +x, indices 0..10 ours)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from psp_ros.sim.config import SimConfig
from psp_ros.sim.physics import wrap_angle
from psp_ros.sim.state import N_PER_TEAM, CommandKind, Commands, WorldState
from psp_ros.skills.kernels import predict_reach, turn_or_dash

HORIZON = 32  # cycles of ball trajectory considered by intercept predictions
_COS_TURN = float(np.cos(0.5))
# CommandKind values as plain ints: enum attribute look-ups cost microseconds in hot loops.
_NONE, _DASH, _TURN, _KICK = (int(k) for k in CommandKind)


@functools.lru_cache(maxsize=4)
def _ball_factors(decay: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-cycle travel factors (1 - decay^t) / (1 - decay), t = 0..HORIZON (as a column),
    and the matching cycle numbers with +inf in the last place (see TeamView.build)."""
    t = np.arange(HORIZON + 1, dtype=float)
    factor = ((1.0 - decay**t) / (1.0 - decay))[:, None]
    t[-1] = np.inf
    return factor, t


@dataclass(slots=True)
class TeamView:
    """A WorldState in the team's own frame plus what every skill needs precomputed once.

    ``ball_path[t]`` is the predicted ball position t cycles ahead (no noise, no contacts);
    ``reach_cycles[i]`` the first t at which player i (0..21) can reach ``ball_path[t]``,
    or HORIZON when it cannot within the horizon.
    """

    state: WorldState
    cfg: SimConfig
    ball_path: np.ndarray  # (HORIZON + 1, 2)
    reach_cycles: np.ndarray  # (22,) int
    kickable: np.ndarray  # (22,) bool
    #: Answers derived from the view, kept for the next team copy that asks the same
    #: (``fastest``, the formation targets): (key object, answer) by name.
    memo: dict[str, tuple[object, object]] = field(default_factory=dict, repr=False,
                                                   compare=False)

    @classmethod
    def build(cls, state: WorldState, cfg: SimConfig) -> TeamView:
        """The view of ``state`` under ``cfg``; the same object again when asked for the
        same ``state`` and ``cfg`` objects as the last time in this process.

        Eleven player nodes composed in one process each ask for the view of the one
        world state they share (``psp_ros.ros.runtime.StateFanOut``): it is computed
        once, not eleven times. That is exact because a view, like the state it is
        built from, is read-only: no skill or team writes into either (the plan
        roll-out moves copies of the positions of its own, never viewed). The headless
        match alternates two states (home's and the mirrored one), so it never hits.
        """
        last = _last_view[0]
        if last is not None and last.state is state and last.cfg is cfg:
            return last
        view = cls._compute(state, cfg)
        _last_view[0] = view  # holds the state, so its id cannot be reused meanwhile
        return view

    @classmethod
    def _compute(cls, state: WorldState, cfg: SimConfig) -> TeamView:
        n = len(state.pos)
        path = np.empty((HORIZON + 1, 2))
        reach = np.empty(n, dtype=np.int64)
        kickable = np.empty(n, dtype=np.bool_)
        predict_reach(state.pos, state.heading, state.ball_pos, state.ball_vel,
                      *_reach_constants(cfg), path, reach, kickable)
        return cls(state, cfg, path, reach, kickable)

    def intercept_point(self, i: int) -> np.ndarray:
        """Where player i (0..21) can first meet the ball (the last predicted point if never)."""
        return self.ball_path[min(int(self.reach_cycles[i]), HORIZON - 1)]

    def fastest(self, candidates: np.ndarray) -> int:
        """The candidate index (0..21) reaching the ball first.

        Reach times are whole cycles, so ties are common; they go to the candidate
        nearer the ball now, not to the lower index: an index rule made every team
        press harder on one wing (its low-numbered side), and plans down the other
        wing look worse than their mirror images."""
        hit = self.memo.get("fastest")
        # The same candidates (never written): the shared _FIELD, or, during a plan run,
        # each copy's own array of the same free players.
        if hit is not None and (hit[0] is candidates or np.array_equal(hit[0], candidates)):
            return hit[1]
        reach = self.reach_cycles[candidates]
        near = candidates[reach == reach.min()]
        if near.size == 1:
            best = int(near[0])
        else:
            d = self.state.pos[near] - self.state.ball_pos
            best = int(near[np.argmin(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])])
        self.memo["fastest"] = (candidates, best)
        return best

    @property
    def goal(self) -> np.ndarray:
        return np.array([self.cfg.pitch.half_length, 0.0])

    @property
    def own_goal(self) -> np.ndarray:
        return np.array([-self.cfg.pitch.half_length, 0.0])


_last_view: list[TeamView | None] = [None]  # TeamView.build's last answer
_ReachConstants = tuple[np.ndarray, float, float, float, float, float, float]
_REACH_CONSTANTS: dict[int, tuple[SimConfig, _ReachConstants]] = {}


def _reach_constants(cfg: SimConfig) -> _ReachConstants:
    """predict_reach's arguments that depend on ``cfg`` only, worked out once per config
    (memoised by identity: every player's view is built every cycle).

    Cycles to get there: one turn when the target is more than 0.5 rad off the body's
    line, then running at top speed; the ball counts as reached 0.2 m inside the
    kickable distance (see kernels.predict_reach).
    """
    hit = _REACH_CONSTANTS.get(id(cfg))
    if hit is not None and hit[0] is cfg:
        return hit[1]
    p, pitch = cfg.physics, cfg.pitch
    factor, _ = _ball_factors(p.ball_decay)
    constants = (factor[:, 0], pitch.half_length + 1.0, pitch.half_width + 1.0,
                 p.kickable_distance - 0.2, p.player_speed_max, _COS_TURN,
                 p.kickable_distance)
    if len(_REACH_CONSTANTS) >= 16:
        _REACH_CONSTANTS.clear()
    _REACH_CONSTANTS[id(cfg)] = (cfg, constants)  # holds cfg, so its id stays its own
    return constants


def go_to(view: TeamView, idx: np.ndarray, targets: np.ndarray, cmd: Commands,
          power: float | np.ndarray = 100.0, tolerance: float | np.ndarray = 0.6) -> None:
    """Turn toward, then dash to, each target (idx: team indices 0..10, targets (k, 2)).

    Players already within ``tolerance`` stop (no command); the dash power falls with the
    remaining distance so players do not overshoot their spot. One call moves a whole
    team: it is the hot path of every team brain (kernels.turn_or_dash).
    """
    idx = np.asarray(idx, dtype=np.int64)
    k = idx.size
    if k == 0:
        return
    go_to_rows(view, idx, np.ascontiguousarray(targets, dtype=np.float64).reshape(k, 2),
               _per_player(power, k), _per_player(tolerance, k), cmd)


def go_to_rows(view: TeamView, idx: np.ndarray, targets: np.ndarray, power: np.ndarray,
               tolerance: np.ndarray, cmd: Commands) -> None:
    """``go_to`` with its arguments already as the kernel takes them: int64 ``idx``
    (k,), C-contiguous float64 ``targets`` (k, 2), ``power`` and ``tolerance`` (k,)."""
    s, p = view.state, view.cfg.physics
    turn_or_dash(idx, targets, power, tolerance, s.pos, s.vel, s.heading, p.inertia_moment,
                 p.max_moment, cmd.kind, cmd.power, cmd.direction)


def _per_player(value: float | np.ndarray, k: int) -> np.ndarray:
    if isinstance(value, np.ndarray) and value.shape == (k,) and value.dtype == np.float64:
        return value
    return np.full(k, value, dtype=np.float64) if np.ndim(value) == 0 else \
        np.ascontiguousarray(value, dtype=np.float64)


def intercept(view: TeamView, i: int, cmd: Commands, power: float = 100.0) -> None:
    """Run to where player i meets the ball first (teams batch this into one go_to)."""
    go_to(view, np.array([i]), view.intercept_point(i)[None, :], cmd, power=power,
          tolerance=0.0)


def kick_to(view: TeamView, i: int, target: np.ndarray, end_speed: float, cmd: Commands) -> float:
    """Kick so the ball passes ``target`` at about ``end_speed`` m/cycle.

    Solves the rcssserver kick model backwards: the wanted ball velocity v0 follows from
    the decay (travel d = (v0 - v_end) / (1 - decay)), the needed acceleration is
    v0 - current ball velocity, and the power is that over this kick's efficiency.
    Returns the speed actually given (less than wanted when the kick is too weak).
    """
    s, p = view.state, view.cfg.physics
    to_target = target - s.ball_pos
    dist = float(np.hypot(to_target[0], to_target[1]))
    speed = min(end_speed + dist * (1.0 - p.ball_decay), p.ball_speed_max)
    want = to_target / max(dist, 1e-9) * speed
    acc = want - s.ball_vel
    rel = s.ball_pos - s.pos[i]
    gap = max(0.0, float(np.hypot(rel[0], rel[1])) - p.player_size - p.ball_size)
    dir_diff = abs(float(wrap_angle(np.arctan2(rel[1], rel[0]) - s.heading[i])))
    eff = p.kick_power_rate * (1.0 - 0.25 * dir_diff / np.pi
                               - 0.25 * min(gap / p.kickable_margin, 1.0))
    need = float(np.hypot(acc[0], acc[1]))
    power = min(need / max(eff, 1e-9), p.max_power)
    cmd.set(i, CommandKind.KICK, power,
            float(wrap_angle(np.arctan2(acc[1], acc[0]) - s.heading[i])))
    return min(need, power * eff)


def pass_to(view: TeamView, i: int, receiver: int, cmd: Commands, lead: float = 1.0) -> None:
    """Pass from i to teammate ``receiver``, slightly ahead of him toward the goal."""
    s = view.state
    target = s.pos[receiver] + np.array([lead, 0.0])
    kick_to(view, i, target, 0.9, cmd)


def shot_target(view: TeamView) -> np.ndarray:
    """The point in the goal mouth farthest (in angle) from the goalkeeper and defenders."""
    s, pitch = view.state, view.cfg.pitch
    half_goal = pitch.goal_width / 2 - 0.6
    ys = np.linspace(-half_goal, half_goal, 9)
    goal_x = pitch.half_length
    points = np.column_stack([np.full_like(ys, goal_x), ys])
    shot = points - s.ball_pos
    shot_ang = np.arctan2(shot[:, 1], shot[:, 0])
    opp = s.pos[N_PER_TEAM:] - s.ball_pos
    opp_dist = np.hypot(opp[:, 0], opp[:, 1])
    opp_ang = np.arctan2(opp[:, 1], opp[:, 0])
    in_front = opp_dist < np.hypot(shot[:, 0], shot[:, 1]).max() + 1.0
    if not in_front.any():
        return points[len(ys) // 2]
    gap = np.abs(wrap_angle(shot_ang[:, None] - opp_ang[None, in_front])).min(axis=1)
    return points[int(np.argmax(gap))]


def shoot(view: TeamView, i: int, cmd: Commands) -> None:
    """Kick at full speed toward shot_target()."""
    kick_to(view, i, shot_target(view), view.cfg.physics.ball_speed_max, cmd)


def dribble(view: TeamView, i: int, target: np.ndarray, cmd: Commands) -> None:
    """Push the ball a few metres toward ``target`` and follow it (kick, then intercept)."""
    s = view.state
    d = target - s.pos[i]
    dist = float(np.hypot(d[0], d[1]))
    step = s.pos[i] + d / max(dist, 1e-9) * min(3.0, max(dist, 0.5))
    kick_to(view, i, step, 0.45, cmd)


def mark_point(view: TeamView, opponent: int, depth: float = 1.5) -> np.ndarray:
    """Where to stand to mark opponent (0..21): between him and our goal, ``depth`` m off."""
    s = view.state
    d = view.own_goal - s.pos[opponent]
    return s.pos[opponent] + d / max(float(np.hypot(d[0], d[1])), 1e-9) * depth


def goalkeeper(view: TeamView, i: int, cmd: Commands, clear_to: np.ndarray
               ) -> np.ndarray | None:
    """Guard the goal: clear when the ball is in reach, else return where to stand or run.

    Returns None when it kicked (the command is written), else the point to go to: the
    interception point when the ball comes into the area and the keeper is first there,
    otherwise a spot 2 m out on the line from the goal centre to the ball.
    """
    s, pitch, p = view.state, view.cfg.pitch, view.cfg.physics
    reach = p.player_size + p.goalie_kickable_margin + p.ball_size
    bx, by = float(s.ball_pos[0]), float(s.ball_pos[1])
    kx, ky = float(s.pos[i, 0]), float(s.pos[i, 1])
    if (bx - kx) ** 2 + (by - ky) ** 2 <= reach * reach \
            and pitch.in_penalty_area(s.pos[i], False):
        kick_to(view, i, clear_to, 1.2, cmd)
        return None
    if view.reach_cycles[i] <= view.reach_cycles[N_PER_TEAM:].min() \
            and pitch.in_penalty_area(view.intercept_point(i), False):
        return view.intercept_point(i)
    gx = -pitch.half_length
    dx, dy = bx - gx, by
    scale = 2.0 / max(math.hypot(dx, dy), 1e-9)
    half_goal = pitch.goal_width / 2
    return np.array([max(gx + dx * scale, gx + 0.5),
                     min(max(dy * scale, -half_goal), half_goal)])
