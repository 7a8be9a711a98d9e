"""The non-planning team: pure individual skills (the paper's baseline)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PER_TEAM, Commands, PlayMode, WorldState
from psp_ros.skills import Orders, TeamView, dribble, goalkeeper, pass_to, shoot
from psp_ros.skills.kernels import shift_formation
from psp_ros.teams.base import Team, register

GOALIE = 0
#: Set pieces taken by the team whose frame the state is in ("LEFT" = us).
OUR_SET_PIECES = frozenset({PlayMode.KICK_OFF_LEFT, PlayMode.KICK_IN_LEFT,
                            PlayMode.CORNER_KICK_LEFT, PlayMode.GOAL_KICK_LEFT})
_FIELD = np.arange(1, N_PER_TEAM)


@dataclass(frozen=True, slots=True)
class Style:
    """How a team positions itself and uses its skills (own frame; metres, cycles)."""

    # Base positions of uniform numbers 1..11 when the ball is at the centre spot.
    formation: tuple[tuple[float, float], ...]
    # The formation shifts by (shift_x * ball_x, shift_y * ball_y), clipped to the pitch.
    shift_x: float = 0.5
    shift_y: float = 0.3
    # Shoot when the ball is this close to the opponent goal centre (m).
    shoot_range: float = 22.0
    # Consider passes up to this length (m) to teammates this much further forward (m).
    pass_range: float = 28.0
    pass_gain: float = 4.0
    # A pass lane is open when no opponent is within this distance of it (m).
    lane_width: float = 3.0
    # The fastest field player goes for the ball only if it gets there within this many
    # cycles (HORIZON or more: always), or, with press_own_half, the ball is in our half.
    press_cycles: int = 50
    press_own_half: bool = True
    # Where the press is keener or slacker: with the ball inside the centre channel
    # (|y| < centre_half_width) the press range is press_cycles_centre instead (None:
    # press_cycles everywhere). This is what makes a defence "of the sides" or "of the
    # centre" more than its shape alone.
    centre_half_width: float = 10.0
    press_cycles_centre: int | None = None
    # Dash power of positioning moves and of the player going for the ball.
    move_power: float = 100.0
    chase_power: float = 100.0
    # A line the field players hold: none of them goes deeper than this x (own frame),
    # to hold the shape or to go for the ball (None: anywhere). The keeper is not held.
    deepest: float | None = None


ATTACKING = Style(
    formation=(
        (-50.0, 0.0), (-25.0, 20.0), (-28.0, 7.0), (-28.0, -7.0), (-25.0, -20.0),
        (-5.0, 22.0), (-8.0, 0.0), (-5.0, -22.0), (10.0, 14.0), (14.0, 0.0), (10.0, -14.0),
    ),
)


def formation_targets(view: TeamView, style: Style) -> np.ndarray:
    """(11, 2) positions of the formation shifted with the ball, within the pitch (a new
    array, the caller's to change; computed once per view and style)."""
    hit = view.memo.get("formation")
    if hit is not None and hit[0] is style:
        return hit[1].copy()
    base, shift, lo, hi = _formation_arrays(style, view.cfg.pitch)
    out = np.empty((N_PER_TEAM, 2))
    shift_formation(base, shift, view.state.ball_pos, lo, hi, GOALIE, out)
    view.memo["formation"] = (style, out)
    return out.copy()


_FORMATIONS: dict[tuple[int, int], tuple[Style, Pitch, tuple[np.ndarray, ...]]] = {}


def _formation_arrays(style: Style, pitch: Pitch) -> tuple[np.ndarray, ...]:
    # Memoised by identity: hashing a Style (a tuple of 11 tuples) every cycle costs
    # more than the look-up saves. The entry holds both objects, so their ids stay theirs.
    entry = _FORMATIONS.get((id(style), id(pitch)))
    if entry is not None and entry[0] is style and entry[1] is pitch:
        return entry[2]
    if len(_FORMATIONS) >= 64:
        _FORMATIONS.clear()
    arrays = (np.array(style.formation, dtype=np.float64),
              np.array([style.shift_x, style.shift_y]),
              np.array([-pitch.half_length + 1.0, -pitch.half_width + 1.0]),
              np.array([pitch.half_length - 2.0, pitch.half_width - 1.0]))
    _FORMATIONS[id(style), id(pitch)] = (style, pitch, arrays)
    return arrays


def open_lane(view: TeamView, start: np.ndarray, end: np.ndarray, width: float) -> bool:
    """No opponent within ``width`` of the segment start-end."""
    opp = view.state.pos[N_PER_TEAM:]
    seg = end - start
    length2 = float(seg @ seg)
    if length2 < 1e-9:
        return True
    t = np.clip((opp - start) @ seg / length2, 0.0, 1.0)
    closest = start + t[:, None] * seg
    d = opp - closest
    return bool(((d[:, 0] ** 2 + d[:, 1] ** 2) > width * width).all())


class SkillTeam(Team):
    """Shared machinery of skill-based teams: chase, handle the ball, hold the shape."""

    style: Style = ATTACKING
    #: Whether ``handle_ball`` and ``clear_target`` are pure (no stream draws, no state),
    #: so that a copy asked for another player's row may skip them (``act_for``).
    #: A team whose ball handling draws from its stream sets this False.
    pure_ball_handling: ClassVar[bool] = True

    def act(self, obs: WorldState) -> Commands:
        view = TeamView.build(obs, self.cfg)
        return self.individual_orders(view).finish(view)

    def act_for(self, obs: WorldState, i: int) -> tuple[int, float, float]:
        view = TeamView.build(obs, self.cfg)
        return self.individual_orders(view, only=i).finish_one(view, i)

    def individual_orders(self, view: TeamView, directed: np.ndarray | None = None,
                          only: int | None = None) -> Orders:
        """Orders from individual skills for every player not ``directed`` by a plan.

        The nearest free player with the ball in reach handles it; otherwise the free
        field player first at the ball goes for it (if within press range); the others
        hold the formation, and the keeper keeps goal. With ``only`` (a player index),
        only that player's orders need be right: the ball handler's and the keeper's
        skills then run only for that player (unless ``pure_ball_handling`` is False).
        """
        st = self.style
        obs = view.state
        orders = Orders.start(formation_targets(view, st), st.move_power, 0.6)
        free = _FIELD if directed is None else _FIELD[~directed[1:]]
        mode = obs.play_mode
        ours_to_play = mode is PlayMode.PLAY_ON or mode in OUR_SET_PIECES
        if ours_to_play and free.size:
            handlers = free[view.kickable[free]]
            if handlers.size:
                i = int(handlers[0])
                if only is None or only == i or not self.pure_ball_handling:
                    self.handle_ball(view, i, orders.cmd)
                orders.written(i)
            else:
                i = view.fastest(free)
                press = st.press_cycles
                if st.press_cycles_centre is not None \
                        and abs(obs.ball_pos[1]) < st.centre_half_width:
                    press = st.press_cycles_centre
                if view.reach_cycles[i] <= press or (
                        st.press_own_half and obs.ball_pos[0] < 0.0):
                    orders.go(i, view.intercept_point(i), st.chase_power)
        keeper_wanted = only is None or only == GOALIE or not self.pure_ball_handling
        if keeper_wanted and (directed is None or not directed[GOALIE]):
            keeper = goalkeeper(view, GOALIE, orders.cmd, clear_to=self.clear_target(view))
            if keeper is None:
                orders.written(GOALIE)
            else:
                orders.go(GOALIE, keeper, st.move_power, 0.3)
        if st.deepest is not None:
            line = orders.targets[1:, 0]
            np.maximum(line, st.deepest, out=line)
        return orders

    def clear_target(self, view: TeamView) -> np.ndarray:
        s = view.state
        side = 1.0 if s.ball_pos[1] >= 0.0 else -1.0
        return np.array([s.ball_pos[0] + 30.0, side * 25.0])

    def handle_ball(self, view: TeamView, i: int, cmd: Commands) -> None:
        """Shoot when close, else pass forward through an open lane, else dribble on."""
        s, st = view.state, self.style
        to_goal = view.goal - s.ball_pos
        if float(np.hypot(to_goal[0], to_goal[1])) < st.shoot_range:
            shoot(view, i, cmd)
            return
        receiver = self.pick_receiver(view, i)
        if receiver is not None:
            pass_to(view, i, receiver, cmd)
            return
        dribble(view, i, self.dribble_target(view, i), cmd)

    def pick_receiver(self, view: TeamView, i: int) -> int | None:
        s, st = view.state, self.style
        best, best_x = None, s.pos[i, 0] + st.pass_gain
        for j in range(1, N_PER_TEAM):
            if j == i:
                continue
            d = s.pos[j] - s.ball_pos
            if float(np.hypot(d[0], d[1])) > st.pass_range or s.pos[j, 0] <= best_x:
                continue
            if open_lane(view, s.ball_pos, s.pos[j], st.lane_width):
                best, best_x = j, s.pos[j, 0]
        return best

    def dribble_target(self, view: TeamView, i: int) -> np.ndarray:
        s = view.state
        return np.array([view.goal[0], 0.5 * s.pos[i, 1]])


@register("non-planning")
class NonPlanningTeam(SkillTeam):
    """Individual skills only: chase, shoot in range, pass forward, dribble to goal."""

    style = ATTACKING
