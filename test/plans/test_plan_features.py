"""Features against hand computations (pitch 105 x 68: half width 34, length 105,
opponent goal G = (52.5, 0)). Roles use (unum N), so role r = index N-1."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from psp_ros.plans import compile_plan, features_of, load_pool, parse_plans, plan_features
from psp_ros.plans import nodes as n
from psp_ros.plans.features import plan_movements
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
    # d = (24.5, 21), w = 1.
    # f1 = 21 / 34; f2 = 0
    # f3 = (|P - G| - |T - G|) / 105 = (52.5 - |(-28, 21)|) / 105 = (52.5 - 35) / 105 = 1/6
    assert np.allclose(features_of(p, state), [21 / 34, 0, 1 / 6])


def test_roll_out_uses_where_earlier_stages_left_the_players(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3)) (role c (unum 4))",
             "(pass a b);(move c (point 36.5 -12))", "(pass b c)")
    state = make_state({1: (0, 0), 2: (24.5, 21), 3: (12.5, -30)}, ball=(0, 0))
    # stage 1  pass a->b: ball (0,0) -> (24.5,21), w 1:   dy +21, gain 52.5 - 35 = 17.5
    #          move c:    (12.5,-30) -> (36.5,-12), w .5: dy +18, gain |(-40,-30)| - |(-16,-12)|
    #                                                            = 50 - 20 = 30
    # stage 2  pass b->c: ball (24.5,21) -> c's NEW place (36.5,-12), w 1:
    #                                                      dy -33, gain 35 - 20 = 15
    # sum w = 2.5
    # f1 = (1*21 + 0.5*18) / 34 / 2.5 = 30 / 85
    # f2 = (1*33) / 34 / 2.5           = 33 / 85
    # f3 = (17.5 + 0.5*30 + 15) / 105 / 2.5 = 47.5 / 262.5
    assert np.allclose(features_of(p, state), [30 / 85, 33 / 85, 47.5 / 262.5])


def test_dribble_moves_ball_and_player_and_shoot_aims_at_goal(make_state) -> None:
    p = plan("(role a (unum 2))", "(dribble a (point 42.5 0))", "(shoot a)")
    state = make_state({1: (22.5, 0)}, ball=(22.5, 0))
    # stage 1 dribble: ball (22.5,0) -> (42.5,0), w 1: gain 30 - 10 = 20 (the dribbler
    #                  moves along, counted once)
    # stage 2 shoot:   ball (42.5,0) -> G, w 1: gain 10 - 0 = 10
    # f3 = (20 + 10) / 105 / 2 = 1/7
    assert np.allclose(features_of(p, state), [0, 0, 1 / 7])
    starts, ends, weights = plan_movements(p, state)
    assert starts.tolist() == [[22.5, 0], [42.5, 0]]
    assert ends.tolist() == [[42.5, 0], [52.5, 0]]
    assert weights.tolist() == [1, 1]


def test_intercept_goes_where_the_ball_goes_and_mark_to_the_opponent(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3)) (role c (unum 4))",
             "(pass a (point 10 17));(intercept b);(mark c (closest_opponent_to c))")
    state = make_state({1: (10, 0), 2: (10, 34), 3: (0, -10), 12: (0, -27)}, ball=(10, 0))
    # pass:      ball (10,0) -> (10,17), w 1:      dy +17, gain 42.5 - |(-42.5,17)|
    # intercept: b (10,34) -> (10,17), w .5:       dy -17, gain |(-42.5,34)| - |(-42.5,17)|
    # mark:      c (0,-10) -> opponent (0,-27), w .5: dy -17, gain |(-52.5,-10)| - |(-52.5,-27)|
    g = np.hypot
    gain = (42.5 - g(42.5, 17)) + 0.5 * (g(42.5, 34) - g(42.5, 17)) \
        + 0.5 * (g(52.5, 10) - g(52.5, 27))
    expected = [17 / 34 / 2, (0.5 * 17 + 0.5 * 17) / 34 / 2, gain / 105 / 2]
    assert np.allclose(features_of(p, state), expected)


def test_pass_and_go(make_state) -> None:
    p = plan("(role a (unum 2)) (role b (unum 3))", "(pass a b);(move a (point 10 -34))",
             "(pass b a)")
    state = make_state({1: (0, 0), 2: (10, 0)}, ball=(0, 0))
    # stage 1 pass (0,0)->(10,0) w1: gain 10; move a (0,0)->(10,-34) w.5: dy -34,
    #         gain 52.5 - |(-42.5,-34)|
    # stage 2 pass b->a: ball (10,0) -> a's new place (10,-34) w1: dy -34,
    #         gain 42.5 - |(-42.5,-34)|
    far = np.hypot(42.5, 34)
    expected = [0, (0.5 * 34 + 34) / 34 / 2.5,
                (10 + 0.5 * (52.5 - far) + (42.5 - far)) / 105 / 2.5]
    assert np.allclose(features_of(p, state), expected)


def test_targets_are_clamped_to_the_pitch(make_state) -> None:
    p = plan("(role a (unum 2))", "(move a (rel a 0 100))")
    state = make_state({1: (52.5, 0)})
    # T = (52.5, 100) is clamped to (52.5, 34): dy = 34 -> f1 = 1; gain = 0 - 34 -> -34/105.
    assert np.allclose(features_of(p, state), [1, 0, -34 / 105])


def test_hold_only_and_unmappable_plans_have_zero_features(make_state) -> None:
    state = make_state()
    assert features_of(plan("(role a (unum 2))", "(hold a)"), state).tolist() == [0, 0, 0]
    # Built directly (the loader rejects it): 11 field roles cannot be mapped.
    roles = tuple(n.RoleMapping(f"r{i}", n.ClosestTo(n.Ball())) for i in range(11))
    move = n.Action(n.ActionKind.MOVE, "r0", n.NamedPoint("opp_goal"))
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
        assert np.all((plain[:, :2] >= 0) & (plain[:, :2] <= 2))
        bound = np.hypot(PITCH.length, PITCH.half_width) / PITCH.length
        assert np.all(np.abs(plain[:, 2]) <= bound)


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
