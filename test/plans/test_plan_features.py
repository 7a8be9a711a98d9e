"""Features against hand computations (pitch 105 x 68: half width 34, length 105,
opponent goal G = (52.5, 0)). Roles use (unum N), so role r = index N-1."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from psp_ros.plans import (
    ball_path,
    compile_plan,
    features_of,
    load_pool,
    parse_plans,
    plan_features,
)
from psp_ros.plans import nodes as n
from psp_ros.sim.geometry import Pitch

PITCH = Pitch()
EXAMPLES = Path(__file__).resolve().parents[2] / "config" / "plans" / "examples"


def plan(roles: str, *stages: str) -> object:
    """A plan with the given '(role ...)' forms and stages given as action lists."""
    count = roles.count("(role ")
    groups = []
    for k, actions in enumerate(stages, 1):
        numbered = " ".join(f"(:action{i} {a})" for i, a in enumerate(actions.split(";"), 1))
        head = f"(:stagenumber {len(stages)}) " if k == 1 else ""
        groups.append(f"({head}(:stage_{k}_success true) {numbered})")
    text = (f"(define (f) (:plan_precondition true) ((:agentnumber {count}) {roles}) "
            f"{' '.join(groups)})")
    return compile_plan(parse_plans(text)[0], PITCH)


def test_single_pass(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3))", "(pass a b)")
    state = make_state({1: (0, 0), 2: (24.5, 21)}, ball=(0, 0))
    # path (0, 0) -> (24.5, 21)
    # f1 = 21 / 34; f2 = 0
    # f3 = (|B0 - G| - min |Bj - G|) / 105 = (52.5 - |(-28, 21)|) / 105 = (52.5 - 35) / 105
    assert np.allclose(features_of(p, state), [21 / 34, 0, 1 / 6])


def test_roll_out_uses_where_earlier_stages_left_the_players(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3)) (role c (unum 4))",
             "(pass a b);(move c (point 36.5 -12))", "(pass b c)")
    state = make_state({1: (0, 0), 2: (24.5, 21), 3: (12.5, -30)}, ball=(0, 0))
    # stage 1: ball (0, 0) -> b (24.5, 21); c runs to (36.5, -12)
    # stage 2: ball -> c's NEW place (36.5, -12), not where c stood
    # path (0, 0), (24.5, 21), (36.5, -12)
    # f1 = (21 - 0) / 34; f2 = (0 - (-12)) / 34
    # |Bj - G| = 52.5, 35, |(-16, -12)| = 20  ->  f3 = (52.5 - 20) / 105
    assert np.allclose(features_of(p, state), [21 / 34, 12 / 34, 32.5 / 105])
    assert ball_path(p, state).tolist() == [[0, 0], [24.5, 21], [36.5, -12]]


def test_a_wing_attack_that_comes_back_inside_counts_toward_its_own_sideline(make_state):
    p = plan("(role a (unum 2)) (role w (unum 3))",
             "(pass a (point 10 25))", "(dribble w (point 40 25))", "(pass w (point 44 2))",
             "(shoot w)")
    state = make_state({1: (0, 0), 2: (9, 24)}, ball=(0, 0))
    # path (0, 0), (10, 25), (40, 25), (44, 2); the shot is left out
    # f1 = 25 / 34; f2 = 0: never right of where it started
    # |Bj - G| = 52.5, |(-42.5, 25)|, |(-12.5, 25)|, |(-8.5, 2)| = 8.732  ->  min 8.732
    assert np.allclose(features_of(p, state), [25 / 34, 0, (52.5 - np.hypot(8.5, 2)) / 105])


def test_sideline_features_say_where_the_plan_plays_not_where_it_started(make_state):
    # The ball is on the left wing at (10, 25). Staying on the wing and coming inside:
    stay = plan("(role w (unum 2))", "(dribble w (point 40 26))")
    inside = plan("(role w (unum 2)) (role c (unum 3))", "(pass w (point 30 -3))")
    state = make_state({1: (10, 25), 2: (0, 0)}, ball=(10, 25))
    # stay:   path (10, 25), (40, 26): f1 = 26 / 34, f2 = 0
    #         |Bj - G| = |(-42.5, 25)| = 49.307, |(-12.5, 26)| = 28.849
    # inside: path (10, 25), (30, -3): f1 = 0 (never left of y = 0), f2 = 3 / 34
    #         |(-22.5, -3)| = 22.699
    b0 = np.hypot(42.5, 25)
    assert np.allclose(features_of(stay, state),
                       [26 / 34, 0, (b0 - np.hypot(12.5, 26)) / 105])
    assert np.allclose(features_of(inside, state), [0, 3 / 34, (b0 - np.hypot(22.5, 3)) / 105])
    # The same wing attack from the middle of the pitch has the same f1: one weight on
    # f1 prefers the left wing wherever the decision is taken.
    middle = make_state({1: (10, 0), 2: (0, 0)}, ball=(10, 0))
    assert features_of(stay, middle)[0] == features_of(stay, state)[0]


def test_dribble_moves_ball_and_player_and_the_shot_is_left_out(make_state) -> None:
    p = plan("(role a (unum 2))", "(dribble a (point 42.5 0))", "(shoot a)")
    state = make_state({1: (22.5, 0)}, ball=(22.5, 0))
    # path (22.5, 0), (42.5, 0): f3 = (30 - 10) / 105; the shot adds nothing
    assert np.allclose(features_of(p, state), [0, 0, 20 / 105])
    assert ball_path(p, state).tolist() == [[22.5, 0], [42.5, 0]]
    # A plan that only shoots moves the ball nowhere first: no features.
    assert features_of(plan("(role a (unum 2))", "(shoot a)"), state).tolist() == [0, 0, 0]


def test_runs_intercepts_and_marks_do_not_move_the_ball(make_state) -> None:
    base = plan("(role a (unum 2)) (role b (unum 3))", "(pass a b)")
    busy = plan("(role a (unum 2)) (role b (unum 3)) (role c (unum 4))",
                "(pass a b);(intercept b);(mark c (closest_opponent_to b))")
    state = make_state({1: (0, 0), 2: (24.5, 21), 3: (5, 5), 12: (20, 20)}, ball=(0, 0))
    assert np.allclose(features_of(busy, state), features_of(base, state))


def test_a_stages_targets_are_where_the_players_stand_when_it_starts(make_state) -> None:
    # The language fixes a stage's targets at its start: a pass to c, with c's run to
    # (36.5, -12) in the same stage, goes to where c stood, not to where c runs.
    p = plan("(role a (unum 2)) (role b (unum 3)) (role c (unum 4))",
             "(move c (point 36.5 -12));(pass a c)", "(pass c b)")
    state = make_state({1: (0, 0), 2: (24.5, 21), 3: (12.5, -30)}, ball=(0, 0))
    # stage 1: ball (0, 0) -> c's place at the start (12.5, -30); c ends at (36.5, -12)
    # stage 2: ball -> b (24.5, 21)
    assert ball_path(p, state).tolist() == [[0, 0], [12.5, -30], [24.5, 21]]


def test_pass_and_go(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3))",
             "(pass a b);(move a (point 30 0))", "(pass b a)")
    state = make_state({1: (0, 0), 2: (20, 10)}, ball=(0, 0))
    # path (0, 0), (20, 10), a's new place (30, 0)
    # f1 = 10 / 34; f2 = 0; |Bj - G| min = 22.5  ->  f3 = (52.5 - 22.5) / 105
    assert np.allclose(features_of(p, state), [10 / 34, 0, 30 / 105])


def test_targets_are_clamped_to_the_pitch(make_state) -> None:
    p = plan("(role a (unum 2))", "(pass a (point 60 40))")
    state = make_state({1: (0, 0)}, ball=(0, 0))
    # target clamped to (52.5, 34): f1 = 1, |B1 - G| = 34  ->  f3 = (52.5 - 34) / 105
    assert np.allclose(features_of(p, state), [1, 0, 18.5 / 105])


def test_hold_only_and_unmappable_plans_have_zero_features(make_state) -> None:
    state = make_state()
    assert features_of(plan("(role a (unum 2))", "(hold a)"), state).tolist() == [0, 0, 0]
    # Built directly (the loader rejects it): 11 field roles cannot be mapped.
    roles = tuple(n.RoleMapping(f"r{i}", n.ClosestTo(n.Ball())) for i in range(11))
    move = n.Action(n.ActionKind.PASS, "r0", n.NamedPoint("opp_goal"))
    stage = n.Stage(1, n.BoolConst(True), n.BoolConst(True), n.BoolConst(False),
                    n.BoolConst(False), (move,))
    unmappable = n.Plan("too_many", n.BoolConst(True), roles, (stage,))
    assert plan_features([unmappable], state, PITCH).tolist() == [[0, 0, 0]]


def test_the_plan_is_rolled_out_on_a_copy(make_state) -> None:
    p = plan("(role a (unum 2))", "(dribble a (point 30 0))")
    state = make_state({1: (0, 0)}, ball=(0, 0))
    features_of(p, state)
    assert state.ball_pos.tolist() == [0, 0] and state.pos[1].tolist() == [0, 0]


def test_plan_features_of_a_pool_and_bounds(make_state) -> None:
    pool = load_pool(EXAMPLES)
    rng = np.random.default_rng(11)
    for _ in range(20):
        pos = rng.uniform([-52.5, -34], [52.5, 34], (22, 2))
        state = make_state(dict(enumerate(pos)), ball=tuple(pos[rng.integers(1, 11)]))
        plain = plan_features(pool.plans, state, PITCH)
        compiled = plan_features([compile_plan(q, PITCH) for q in pool.plans], state, PITCH)
        assert plain.shape == (len(pool), 3)
        assert np.array_equal(plain, compiled)
        assert np.all((plain[:, :2] >= 0) & (plain[:, :2] <= 1))
        bound = np.hypot(PITCH.length, PITCH.half_width) / PITCH.length
        assert np.all((plain[:, 2] >= 0) & (plain[:, 2] <= bound))


@pytest.mark.parametrize(("name", "sideline"), [
    ("switch_right_to_left", 0), ("diagonal_switch_left_to_right", 1),
])
def test_switches_of_play_point_to_their_sideline(make_state, name, sideline) -> None:
    pool = load_pool(EXAMPLES)
    p = compile_plan(pool.plans[pool.index(name)], PITCH)
    # Ball with index 5 on the matching wing, team-mates spread over the pitch.
    y = -25 if sideline == 0 else 25
    players = {1: (-30, 0), 2: (-20, -25), 3: (-20, 25), 4: (0, 0), 5: (0, y), 6: (10, 28),
               7: (10, -28), 8: (20, 0), 9: (30, 10), 10: (30, -10)}
    f = features_of(p, make_state(players, ball=(0, y), owner=5))
    assert f[sideline] > 0.3 and f[1 - sideline] < 0.1 and f[2] > 0


def test_features_are_those_of_a_roll_out_through_the_resolved_stages() -> None:
    # features_of resolves each stage's targets itself; this is the roll-out through
    # CompiledStage.resolve (what the executor runs), on real match states, bit for bit.
    from plan_states import match_states, pool45

    from psp_ros.plans.eval import EvalContext

    plans = pool45(PITCH)
    hx, hy = PITCH.half_length, PITCH.half_width

    def reference(plan, state, binding):
        projected = state.copy()
        ctx = EvalContext(projected, plan.pitch, binding)
        path = [np.clip(projected.ball_pos, [-hx, -hy], [hx, hy])]
        for stage in plan.stages:
            actions = stage.resolve(ctx)
            ball = next((a for a in actions if a.kind.moves_ball), None)
            ball_to = None if ball is None else np.clip(ball.target, [-hx, -hy], [hx, hy])
            for a in actions:
                if a.kind in (n.ActionKind.MOVE, n.ActionKind.DRIBBLE):
                    projected.pos[a.player] = np.clip(a.target, [-hx, -hy], [hx, hy])
                elif a.kind is n.ActionKind.INTERCEPT and ball_to is not None:
                    projected.pos[a.player] = ball_to
            if ball_to is not None:
                projected.ball_pos[:] = ball_to
                if ball.kind is not n.ActionKind.SHOOT:
                    path.append(ball_to)
        path = np.array(path)
        if len(path) < 2:
            return path, np.zeros(3)
        to_goal = np.hypot(path[:, 0] - hx, path[:, 1])
        return path, np.array([max(0.0, path[1:, 1].max()) / hy,
                               max(0.0, -path[1:, 1].min()) / hy,
                               (to_goal[0] - to_goal.min()) / PITCH.length])

    rolled = 0
    for _, state in match_states("psp", 4):
        for plan in plans:
            binding = plan.map_roles(state)
            if binding is None:
                continue
            path, features = reference(plan, state, binding)
            assert ball_path(plan, state, binding).tobytes() == path.tobytes()
            assert features_of(plan, state, binding).tobytes() == features.tobytes()
            rolled += len(path) > 1
    assert rolled > 1000
