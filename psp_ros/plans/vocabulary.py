"""Named pitch places and play-mode names of the plan language, in our team's frame.

Our frame: +x toward the opponent goal, +y toward the LEFT sideline when facing it.
"left"/"right" in every name follow that: ``left_wing`` is y > 0, and
``own_goal_left_post`` is the post at +y, as seen by our players attacking +x.
The places depend on the :class:`Pitch` dimensions, so each entry is a function of it.
"""

from __future__ import annotations

from collections.abc import Callable

from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import PlayMode

#: Distance of the penalty spot from the goal line (Laws of the Game, rcssserver).
PENALTY_SPOT_DISTANCE = 11.0

PointFn = Callable[[Pitch], tuple[float, float]]
RectFn = Callable[[Pitch], tuple[float, float, float, float]]  # x_min, y_min, x_max, y_max

POINTS: dict[str, PointFn] = {
    "centre_spot": lambda p: (0.0, 0.0),
    "opp_goal": lambda p: (p.half_length, 0.0),
    "own_goal": lambda p: (-p.half_length, 0.0),
    "opp_goal_left_post": lambda p: (p.half_length, p.goal_width / 2),
    "opp_goal_right_post": lambda p: (p.half_length, -p.goal_width / 2),
    "own_goal_left_post": lambda p: (-p.half_length, p.goal_width / 2),
    "own_goal_right_post": lambda p: (-p.half_length, -p.goal_width / 2),
    "opp_penalty_spot": lambda p: (p.half_length - PENALTY_SPOT_DISTANCE, 0.0),
    "own_penalty_spot": lambda p: (-p.half_length + PENALTY_SPOT_DISTANCE, 0.0),
    "opp_left_corner": lambda p: (p.half_length, p.half_width),
    "opp_right_corner": lambda p: (p.half_length, -p.half_width),
    "own_left_corner": lambda p: (-p.half_length, p.half_width),
    "own_right_corner": lambda p: (-p.half_length, -p.half_width),
}

REGIONS: dict[str, RectFn] = {
    "pitch": lambda p: (-p.half_length, -p.half_width, p.half_length, p.half_width),
    "own_half": lambda p: (-p.half_length, -p.half_width, 0.0, p.half_width),
    "opp_half": lambda p: (0.0, -p.half_width, p.half_length, p.half_width),
    "defensive_third": lambda p: (
        -p.half_length, -p.half_width, -p.length / 6, p.half_width
    ),
    "middle_third": lambda p: (-p.length / 6, -p.half_width, p.length / 6, p.half_width),
    "attacking_third": lambda p: (p.length / 6, -p.half_width, p.half_length, p.half_width),
    # The three channels split the width at the penalty-area edges.
    "left_wing": lambda p: (
        -p.half_length, p.penalty_area_width / 2, p.half_length, p.half_width
    ),
    "centre_channel": lambda p: (
        -p.half_length, -p.penalty_area_width / 2, p.half_length, p.penalty_area_width / 2
    ),
    "right_wing": lambda p: (
        -p.half_length, -p.half_width, p.half_length, -p.penalty_area_width / 2
    ),
    "opp_penalty_area": lambda p: (
        p.half_length - p.penalty_area_length, -p.penalty_area_width / 2,
        p.half_length, p.penalty_area_width / 2,
    ),
    "own_penalty_area": lambda p: (
        -p.half_length, -p.penalty_area_width / 2,
        -p.half_length + p.penalty_area_length, p.penalty_area_width / 2,
    ),
    "opp_goal_area": lambda p: (
        p.half_length - p.goal_area_length, -p.goal_area_width / 2,
        p.half_length, p.goal_area_width / 2,
    ),
    "own_goal_area": lambda p: (
        -p.half_length, -p.goal_area_width / 2,
        -p.half_length + p.goal_area_length, p.goal_area_width / 2,
    ),
}

#: ``(play_mode NAME)`` names. Plans see the state in our frame, where the LEFT side
#: is always us, so ``our_kick_in`` is PlayMode.KICK_IN_LEFT.
PLAY_MODES: dict[str, PlayMode] = {
    "before_kick_off": PlayMode.BEFORE_KICK_OFF,
    "play_on": PlayMode.PLAY_ON,
    "time_over": PlayMode.TIME_OVER,
    "our_kick_off": PlayMode.KICK_OFF_LEFT,
    "their_kick_off": PlayMode.KICK_OFF_RIGHT,
    "our_kick_in": PlayMode.KICK_IN_LEFT,
    "their_kick_in": PlayMode.KICK_IN_RIGHT,
    "our_corner_kick": PlayMode.CORNER_KICK_LEFT,
    "their_corner_kick": PlayMode.CORNER_KICK_RIGHT,
    "our_goal_kick": PlayMode.GOAL_KICK_LEFT,
    "their_goal_kick": PlayMode.GOAL_KICK_RIGHT,
    "we_scored": PlayMode.GOAL_LEFT,
    "they_scored": PlayMode.GOAL_RIGHT,
}

#: ``(ball_owner X)`` values other than a role name.
OWNER_SIDES = ("ours", "theirs", "none")


def play_mode_hint(name: str) -> str:
    """Extra help when someone writes rcssserver's side-specific name (``kick_in_left``)."""
    for suffix, prefix in (("_left", "our_"), ("_right", "their_")):
        if name.endswith(suffix) and prefix + name[: -len(suffix)] in PLAY_MODES:
            return (
                f" (plans see the state in our team's frame: write "
                f"{prefix + name[: -len(suffix)]!r})"
            )
    return ""
