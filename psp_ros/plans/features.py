"""The three plan features of the paper: how far a plan moves the ball and players
toward (1) the left sideline (+y), (2) the right sideline (-y), (3) the opponent goal.

The plan is rolled out symbolically from the current state: roles are mapped, then
stage after stage every action's target is resolved in the *projected* state (where
the earlier stages left the ball and the players) and every mover is put at its
target; opponents stay where they are. Each action with a mover gives a start P, an
end T (both clamped to the pitch) and a weight w:

    pass, shoot      ball from its place to the target          w = 1
    dribble          ball (and dribbler) to the target          w = 1
    move             player to the target                       w = 0.5
    intercept        player to where the ball ends this stage   w = 0.5
    mark             player to the marked opponent              w = 0.5
    hold             nothing

With d = T - P and G the opponent goal centre, summing over all actions:

    f1 = sum w * max(0,  d_y) / half_width  / sum w
    f2 = sum w * max(0, -d_y) / half_width  / sum w
    f3 = sum w * (|P - G| - |T - G|) / length  / sum w

so f1, f2 are in [0, 2] and |f3| <= sqrt(L^2 + (W/2)^2) / L (1.05 on 105 x 68). A plan
whose roles cannot be mapped, or with no moving action, has features (0, 0, 0).
docs/plan-language.md ("Features") has a worked example.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from psp_ros.plans.eval import CompiledPlan, EvalContext, compile_plan
from psp_ros.plans.nodes import ActionKind, Plan
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import WorldState

#: Weight of an action that moves the ball (pass, dribble, shoot).
BALL_WEIGHT = 1.0
#: Weight of an action that moves only a player (move, intercept, mark).
PLAYER_WEIGHT = 0.5

N_FEATURES = 3
FEATURE_NAMES = ("toward_left_sideline", "toward_right_sideline", "toward_opponent_goal")


def plan_movements(
    plan: CompiledPlan, state: WorldState, binding: Mapping[str, int] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The roll-out: start points (k, 2), end points (k, 2) and weights (k,) of the
    plan's k moving actions, in stage order, clamped to the pitch. Empty if the roles
    cannot be mapped."""
    if binding is None:
        binding = plan.map_roles(state)
    empty = np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
    if binding is None:
        return empty
    pitch = plan.pitch
    low = np.array([-pitch.half_length, -pitch.half_width])
    high = -low
    projected = state.copy()
    ctx = EvalContext(projected, pitch, binding)
    starts, ends, weights = [], [], []
    for stage in plan.stages:
        actions = stage.resolve(ctx)
        ball_to = next((a.target for a in actions if a.kind.moves_ball), None)
        players_to: list[tuple[int, np.ndarray]] = []
        for act in actions:
            if act.kind is ActionKind.HOLD:  # nobody moves
                continue
            player = projected.pos[act.player]
            if act.kind.moves_ball:
                start, end, w = projected.ball_pos, act.target, BALL_WEIGHT
            elif act.kind is ActionKind.MOVE:
                start, end, w = player, act.target, PLAYER_WEIGHT
            elif act.kind is ActionKind.INTERCEPT:
                # The interceptor goes where the ball ends up in this stage.
                start, w = player, PLAYER_WEIGHT
                end = projected.ball_pos if ball_to is None else ball_to
            else:  # mark
                start, end, w = player, projected.pos[act.opponent], PLAYER_WEIGHT
            # Copies: the projected state changes below.
            starts.append(start.copy())
            ends.append(end.copy())
            weights.append(w)
            if act.kind is not ActionKind.PASS and act.kind is not ActionKind.SHOOT:
                players_to.append((act.player, end))
        # Everyone arrives at the end of the stage; the next stage starts from there.
        if ball_to is not None:
            projected.ball_pos[:] = np.clip(ball_to, low, high)
        for index, end in players_to:
            projected.pos[index] = np.clip(end, low, high)
    if not weights:
        return empty
    return (np.clip(np.array(starts), low, high), np.clip(np.array(ends), low, high),
            np.array(weights))


def features_of(
    plan: CompiledPlan, state: WorldState, binding: Mapping[str, int] | None = None
) -> np.ndarray:
    """The plan's feature vector (3,) in ``state`` (our frame)."""
    starts, ends, weights = plan_movements(plan, state, binding)
    if weights.size == 0:
        return np.zeros(N_FEATURES)
    pitch = plan.pitch
    goal = pitch.goal_centre()
    dy = ends[:, 1] - starts[:, 1]
    gain = np.linalg.norm(starts - goal, axis=1) - np.linalg.norm(ends - goal, axis=1)
    per_action = np.stack([
        np.maximum(dy, 0.0) / pitch.half_width,
        np.maximum(-dy, 0.0) / pitch.half_width,
        gain / pitch.length,
    ])
    return per_action @ weights / weights.sum()


def plan_features(
    plans: Sequence[Plan | CompiledPlan], state: WorldState, pitch: Pitch
) -> np.ndarray:
    """Features (n, 3) of ``plans`` in ``state``; rows of zeros for unmappable plans.

    Plain :class:`Plan` objects are compiled for ``pitch`` on each call; pass
    :class:`CompiledPlan` objects on a hot path.
    """
    out = np.zeros((len(plans), N_FEATURES))
    for i, plan in enumerate(plans):
        compiled = plan if isinstance(plan, CompiledPlan) else compile_plan(plan, pitch)
        out[i] = features_of(compiled, state)
    return out
