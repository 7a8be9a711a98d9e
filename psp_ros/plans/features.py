"""The three plan features of the paper: how far a plan takes the ball toward (1) the
left sideline (+y), (2) the right sideline (-y), (3) the opponent goal.

The plan is rolled out symbolically from the current state: roles are mapped, then
stage after stage every action's target is resolved in the *projected* state (where
the earlier stages left the ball and our players; opponents stay where they are). The
roll-out gives the ball's path B_0 (where it is now), B_1, ... B_k: the targets of the
plan's passes and dribbles in order, clamped to the pitch. The final shot is left out:
nearly every plan ends with one, so it would tell the plans apart by nothing. With G the
opponent goal centre:

    f1 = max(0, max_{j>=1} B_j.y) / half_width     how far out on the left it takes the ball
    f2 = max(0, -min_{j>=1} B_j.y) / half_width    ... and on the right
    f3 = (|B_0 - G| - min_j |B_j - G|) / length    how much closer to goal it gets

so f1, f2 are in [0, 1] and f3 in [0, sqrt(L^2 + (W/2)^2) / L] (1.05 on 105 x 68). A
plan that cannot be mapped, or never moves the ball before its shot, has (0, 0, 0).

Why the sideline features say where on the pitch's width the plan takes the ball
(measured from the pitch's long axis, y = 0), not how far it moves it sideways: so that
one theta means "the wings" or "the centre" wherever the decision is taken. With the
ball on the left wing, the attack that stays on that wing moves it sideways by little
and the attacks that come inside move it a lot toward the right; with the ball in the
middle, the wing attacks are the ones that move it far. Measured as the sideways
excursion (psp-features/v2), a wing attack's weight therefore changed sign with the side
the ball was on, and across the decisions of a match against a centre-defending team the
wing attacks differed from the other active plans by about nothing (commit 01a3296 has
the figures): no theta preferred them. test_sideline_features_say_where_the_plan_plays
shows the property on a hand-built state. (v1 summed every movement of ball and players,
so attacks that go out and come back in looked like centre attacks.) Players' runs only
serve the ball's path, and are left out. docs/plan-language.md has a worked example.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from psp_ros.plans.eval import CompiledPlan, EvalContext, compile_plan
from psp_ros.plans.nodes import BALL_ACTIONS, ActionKind, Plan
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import WorldState

N_FEATURES = 3
FEATURE_NAMES = ("toward_left_sideline", "toward_right_sideline", "toward_opponent_goal")
#: Identifies this definition in saved policies: theta means nothing under another one.
FEATURE_DEFINITION = "psp-features/v3: ball-path reach left, right, goalward"


def feature_count_problem(n_features: int) -> str | None:
    """What is wrong with learner settings whose theta has ``n_features`` weights, for
    plans that have ``N_FEATURES`` features; None when they fit."""
    if n_features == N_FEATURES:
        return None
    return (f"n_features is {n_features}, but a plan has {N_FEATURES} features "
            f"({FEATURE_DEFINITION}): set n_features: {N_FEATURES} and {N_FEATURES} "
            f"theta_init values")


def _clamped(p: np.ndarray, hx: float, hy: float) -> tuple[float, float]:
    """``p`` clamped to [-hx, hx] x [-hy, hy]: the values ``np.clip`` gives (NaN stays
    NaN), a tenth of its cost on a 2-vector (a decision rolls out every active plan)."""
    x, y = p.tolist()
    return min(max(x, -hx), hx), min(max(y, -hy), hy)


def ball_path(plan: CompiledPlan, state: WorldState,
              binding: Mapping[str, int] | None = None) -> np.ndarray:
    """The roll-out: (k + 1, 2) ball positions, from the ball now through the targets of
    the plan's passes and dribbles (not its shots), clamped to the pitch. Empty (0, 2)
    if the roles cannot be mapped."""
    if binding is None:
        binding = plan.map_roles(state)
    if binding is None:
        return np.zeros((0, 2))
    return np.array(_roll_out(plan, state, binding))


def _roll_out(plan: CompiledPlan, state: WorldState, binding: Mapping[str, int]
              ) -> list[tuple[float, float]]:
    """``ball_path`` as a list of points. Each stage's targets are resolved in the
    projected state first (as ``CompiledStage.resolve`` does, without building its
    actions: only the kind, the player and the clamped target serve here), then its
    players and the ball move."""
    pitch = plan.pitch
    hx, hy = pitch.half_length, pitch.half_width
    # Formulas read the projected state and never write it; only the positions of our
    # players and of the ball change, so only those are copied.
    pos, ball_pos = state.pos.copy(), state.ball_pos.copy()
    projected = WorldState(cycle=state.cycle, play_mode=state.play_mode, score=state.score,
                           ball_pos=ball_pos, ball_vel=state.ball_vel, pos=pos,
                           vel=state.vel, heading=state.heading,
                           ball_owner=state.ball_owner, reward=state.reward,
                           mode_cycle=state.mode_cycle, extra=state.extra)
    ctx = EvalContext(projected, pitch, binding)
    path = [_clamped(ball_pos, hx, hy)]
    for stage in plan.stages:
        resolved = [(ca.action.kind, binding[ca.action.role],
                     None if ca.target is None else _clamped(ca.target(ctx), hx, hy))
                    for ca in stage.actions]
        ball = next((r for r in resolved if r[0] in BALL_ACTIONS), None)
        ball_to = None if ball is None else ball[2]
        for kind, player, target in resolved:  # everyone arrives at the end of the stage
            if kind is ActionKind.MOVE or kind is ActionKind.DRIBBLE:
                pos[player] = target
            elif kind is ActionKind.INTERCEPT and ball_to is not None:
                pos[player] = ball_to
        if ball_to is not None:
            ball_pos[:] = ball_to
            if ball[0] is not ActionKind.SHOOT:
                path.append(ball_to)
    return path


def features_of(
    plan: CompiledPlan, state: WorldState, binding: Mapping[str, int] | None = None
) -> np.ndarray:
    """The plan's feature vector (3,) in ``state`` (our frame)."""
    path = ball_path(plan, state, binding)
    if len(path) < 2:
        return np.zeros(N_FEATURES)
    pitch = plan.pitch
    ys = path[1:, 1]  # where the plan takes the ball, not where it is now
    to_goal = np.hypot(path[:, 0] - pitch.half_length, path[:, 1])
    return np.array([
        max(0.0, float(ys.max())) / pitch.half_width,
        max(0.0, -float(ys.min())) / pitch.half_width,
        (float(to_goal[0]) - float(to_goal.min())) / pitch.length,
    ])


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
