"""Evaluation on hand-built states: regions, points, numbers, conditions, role mapping."""

from __future__ import annotations

import numpy as np
import pytest

from psp_ros.plans import (
    active_plans,
    compile_condition,
    compile_number,
    compile_plan,
    compile_point,
    compile_region,
    map_roles,
    parse_plans,
)
from psp_ros.plans import nodes as n
from psp_ros.plans.eval import EvalContext, roles_used
from psp_ros.plans.shapes import CircleShape, RectShape, TriShape
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import PlayMode

PITCH = Pitch()

# A wrapper plan lets the tests write any formula in the language itself; roles
# a (unum 2 = index 1) and b (unum 3 = index 2) are available to it.
WRAPPER = """(define (t) (:plan_precondition {cond})
  ((:agentnumber 2) (role a (unum 2)) (role b (unum 3)))
  ((:stagenumber 1) (:stage_1_success {stage}) (:action1 (hold a))))"""
BINDING = {"a": 1, "b": 2}


def condition(text: str, state, stage_cycles: int = 0) -> bool:
    plan = parse_plans(WRAPPER.format(cond="true", stage=text))[0]
    fn = compile_condition(plan.stages[0].success, PITCH)
    return fn(EvalContext(state, PITCH, BINDING, stage_cycles))


def number(text: str, state) -> float:
    plan = parse_plans(WRAPPER.format(cond=f"(< {text} 0)", stage="true"))[0]
    return compile_number(plan.precondition.left, PITCH)(EvalContext(state, PITCH, BINDING))


def point(text: str, state) -> np.ndarray:
    plan = parse_plans(WRAPPER.format(cond=f"(< (dist {text} ball) 0)", stage="true"))[0]
    node = plan.precondition.left.a
    return compile_point(node, PITCH)(EvalContext(state, PITCH, BINDING))


def region(text: str, state):
    plan = parse_plans(WRAPPER.format(cond=f"(ball_in {text})", stage="true"))[0]
    return compile_region(plan.precondition.region, PITCH)(EvalContext(state, PITCH, BINDING))


# --- regions ---------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "inside", "outside"), [
    ("pitch", [(52.5, 34), (-52.5, -34), (0, 0)], [(52.6, 0), (0, -34.1)]),
    ("own_half", [(-10, 5), (0, 0)], [(0.1, 0)]),
    ("opp_half", [(10, -5), (0, 30)], [(-0.1, 0)]),
    ("defensive_third", [(-17.5, 0), (-50, 30)], [(-17.4, 0)]),
    ("middle_third", [(-17.5, 0), (17.5, -34)], [(17.6, 0), (-17.6, 0)]),
    ("attacking_third", [(17.5, 0), (52.5, 34)], [(17.4, 0)]),
    ("left_wing", [(0, 20.16), (-50, 34), (50, 25)], [(0, 20), (0, -25)]),
    ("right_wing", [(0, -20.16), (50, -25)], [(0, -20), (0, 25)]),
    ("centre_channel", [(0, 20.16), (0, -20.16), (40, 0)], [(0, 20.2), (0, -21)]),
    ("opp_penalty_area", [(36, 20.16), (52.5, -20.16), (45, 0)], [(35.9, 0), (40, 20.2)]),
    ("own_penalty_area", [(-36, 0), (-52.5, 20.16)], [(-35.9, 0)]),
    ("opp_goal_area", [(47, 9.16), (52.5, 0)], [(46.9, 0), (50, 9.2)]),
    ("own_goal_area", [(-47, -9.16)], [(-46.9, 0)]),
])
def test_named_regions_in_our_frame(make_state, name, inside, outside) -> None:
    shape = region(name, make_state())
    assert all(shape.contains(np.array(p, dtype=float)) for p in inside)
    assert not any(shape.contains(np.array(p, dtype=float)) for p in outside)


def test_rect_takes_corners_in_any_order_and_expressions(make_state) -> None:
    state = make_state(ball=(10, 5))
    shape = region("(rect (ball_x) 0 0 (ball_y))", state)
    assert (shape.x_min, shape.y_min, shape.x_max, shape.y_max) == (0, 0, 10, 5)
    assert shape.contains(np.array([10.0, 5.0])) and not shape.contains(np.array([10.1, 5.0]))


def test_circle_and_triangle(make_state) -> None:
    state = make_state({1: (3, 4)}, ball=(0, 0))
    circle = region("(circle ball 5)", state)
    assert circle.contains(np.array([3.0, 4.0]))  # on the boundary
    assert not circle.contains(np.array([3.1, 4.0]))
    tri = region("(tri ball (point 10 0) a)", state)  # corners (0,0) (10,0) (3,4)
    assert tri.contains(np.array([3.0, 1.0])) and tri.contains(np.array([5.0, 0.0]))
    assert not tri.contains(np.array([3.0, 4.1])) and not tri.contains(np.array([-0.1, 0.0]))


def test_flat_triangle_contains_only_its_segment() -> None:
    flat = TriShape(np.array([0.0, 0.0]), np.array([10.0, 0.0]), np.array([5.0, 0.0]))
    pts = np.array([[5.0, 0.0], [11.0, 0.0], [5.0, 0.1]])
    assert flat.contains_many(pts).tolist() == [True, False, False]


@pytest.mark.parametrize("shape", [
    RectShape(-10, 20, 30, -5),
    CircleShape(np.array([3.0, -2.0]), 12.5),
    CircleShape(np.array([3.0, -2.0]), -1.0),
    TriShape(np.array([0.0, 0.0]), np.array([30.0, 10.0]), np.array([-5.0, 25.0])),
    TriShape(np.array([0.0, 0.0]), np.array([-5.0, 25.0]), np.array([30.0, 10.0])),
], ids=["rect", "circle", "empty-circle", "tri-ccw", "tri-cw"])
def test_vectorised_containment_and_distance_match_a_plain_loop(shape) -> None:
    rng = np.random.default_rng(3)
    pts = rng.uniform(-40, 40, (500, 2))
    loop = np.array([shape.contains(p) for p in pts])
    assert np.array_equal(shape.contains_many(pts), loop)
    if isinstance(shape, CircleShape) and shape.radius < 0:
        assert loop.sum() == 0  # a negative radius holds no point
    else:  # some points in, some out: the comparison above says something
        assert 0 < loop.sum() < len(pts)
    distance = shape.distance_many(pts)
    assert np.all(distance[loop] == 0) and np.all(distance[~loop] > 0)
    # Distance outside: no farther than the nearest of many points sampled inside.
    inside = pts[loop]
    if len(inside):
        nearest = np.min(np.linalg.norm(pts[~loop][:, None] - inside[None], axis=2), axis=1)
        assert np.all(distance[~loop] <= nearest + 1e-9)


# --- points and numbers ----------------------------------------------------------------


def test_points(make_state) -> None:
    state = make_state({1: (10, 10), 11: (14, 13), 12: (-5, 0)}, ball=(1, 2))
    assert point("ball", state).tolist() == [1, 2]
    assert point("a", state).tolist() == [10, 10]
    assert point("(point 30 -20)", state).tolist() == [30, -20]
    assert point("(rel a -2 3.5)", state).tolist() == [8, 13.5]
    assert point("(rel ball (x a) 0)", state).tolist() == [11, 2]
    # 5 m from a (10,10) toward (14,13): direction (0.8, 0.6).
    assert np.allclose(point("(toward a (point 14 13) 5)", state), [14, 13])
    assert np.allclose(point("(toward a (point 14 13) 10)", state), [18, 16])
    assert point("(toward a a 5)", state).tolist() == [10, 10]  # no direction: stays
    assert point("(closest_opponent_to a)", state).tolist() == [14, 13]
    assert point("(closest_opponent_to (point -10 0))", state).tolist() == [-5, 0]


@pytest.mark.parametrize(("name", "xy"), [
    ("centre_spot", (0, 0)), ("opp_goal", (52.5, 0)), ("own_goal", (-52.5, 0)),
    ("opp_goal_left_post", (52.5, 7.01)), ("opp_goal_right_post", (52.5, -7.01)),
    ("own_goal_left_post", (-52.5, 7.01)), ("own_goal_right_post", (-52.5, -7.01)),
    ("opp_penalty_spot", (41.5, 0)), ("own_penalty_spot", (-41.5, 0)),
    ("opp_left_corner", (52.5, 34)), ("opp_right_corner", (52.5, -34)),
    ("own_left_corner", (-52.5, 34)), ("own_right_corner", (-52.5, -34)),
])
def test_named_points(make_state, name, xy) -> None:
    assert np.allclose(point(name, make_state()), xy)


def test_numbers(make_state) -> None:
    state = make_state({1: (3, 4), 2: (6, 8), 11: (0, 1), 12: (1, 0), 13: (20, 20)},
                       ball=(0, 0))
    assert number("(dist a ball)", state) == 5
    assert number("(dist a b)", state) == 5
    assert number("(ball_x)", state) == 0 and number("(y b)", state) == 8
    assert number("(opponents_in (circle ball 2))", state) == 2
    assert number("(teammates_in (circle ball 9))", state) == 1  # a, not b (at 10 m)
    assert number("(teammates_in (circle ball 10))", state) == 2
    assert number("-7.5", state) == -7.5


# --- conditions ------------------------------------------------------------------------


def test_logic_and_comparisons(make_state) -> None:
    state = make_state(ball=(10, -3))
    assert condition("true", state) and not condition("false", state)
    assert condition("(and (> (ball_x) 9) (< (ball_y) 0) (>= (ball_x) 10))", state)
    assert not condition("(and (> (ball_x) 9) (> (ball_y) 0))", state)
    assert condition("(or (> (ball_x) 11) (<= (ball_y) -3))", state)
    assert condition("(not (ball_in own_half))", state)
    assert condition("(ball_in right_wing)", make_state(ball=(0, -30)))


@pytest.mark.parametrize(("owner", "ours", "theirs", "none", "role_a"), [
    (-1, False, False, True, False),
    (1, True, False, False, True),
    (5, True, False, False, False),
    (11, False, True, False, False),
])
def test_ball_owner(make_state, owner, ours, theirs, none, role_a) -> None:
    state = make_state(owner=owner)
    assert condition("(ball_owner ours)", state) == ours
    assert condition("(ball_owner theirs)", state) == theirs
    assert condition("(ball_owner none)", state) == none
    assert condition("(ball_owner a)", state) == role_a


def test_player_in_and_stage_cycles(make_state) -> None:
    state = make_state({1: (30, 25), 2: (0, 0)})
    assert condition("(player_in a left_wing)", state)
    assert not condition("(player_in b left_wing)", state)
    assert condition("(> (stage_cycles) 30)", state, stage_cycles=31)
    assert not condition("(> (stage_cycles) 30)", state, stage_cycles=30)


def test_play_modes_are_read_in_our_frame(make_state) -> None:
    # The right team's kick-in, seen by the right team itself (mirrored state): ours.
    world = make_state(mode=PlayMode.KICK_IN_RIGHT)
    assert condition("(play_mode their_kick_in)", world)
    assert condition("(play_mode our_kick_in)", world.mirrored())
    assert condition("(play_mode play_on our_corner_kick)", make_state(mode=PlayMode.PLAY_ON))
    assert condition("(play_mode we_scored)", make_state(mode=PlayMode.GOAL_LEFT))
    assert not condition("(play_mode we_scored)", make_state(mode=PlayMode.GOAL_LEFT).mirrored())


def test_mirrored_state_swaps_wings_and_owners(make_state) -> None:
    # The right team (index 12) has the ball at (30, -25): in the world frame that is
    # the right wing of the left team's attacking half; the right team, attacking -x,
    # sees it on its own left wing, in its own half.
    world = make_state({12: (30, -25)}, ball=(30, -25), owner=12)
    assert condition("(and (ball_owner theirs) (ball_in right_wing) (ball_in opp_half))", world)
    mirrored = world.mirrored()
    assert condition("(and (ball_owner ours) (ball_in left_wing) (ball_in own_half))", mirrored)


# --- role mapping ----------------------------------------------------------------------

MAPPING = """(define (m) (:plan_precondition true)
  ((:agentnumber {count}) {roles})
  ((:stagenumber 1) (:stage_1_success true) (:action1 (hold {first}))))"""


def mapping_plan(*roles: str) -> n.Plan:
    text = MAPPING.format(count=len(roles), roles=" ".join(roles),
                          first=roles[0].split()[1])
    return parse_plans(text)[0]


def test_mapping_excludes_roles_already_mapped(make_state) -> None:
    state = make_state({1: (0, 0), 2: (1, 0), 3: (20, 0)}, ball=(0, 0))
    plan = mapping_plan("(role p (closest_to ball))", "(role q (closest_to ball))",
                        "(role r (closest_to ball))")
    assert map_roles(plan, state, PITCH) == {"p": 1, "q": 2, "r": 3}


def test_goalkeeper_is_excluded_unless_named_by_unum(make_state) -> None:
    state = make_state({0: (-50, 0), 1: (-45, 0)}, ball=(-50, 0))
    assert map_roles(mapping_plan("(role p (closest_to ball))"), state, PITCH) == {"p": 1}
    plan = mapping_plan("(role keeper (unum 1))", "(role p (closest_to ball))")
    assert map_roles(plan, state, PITCH) == {"keeper": 0, "p": 1}


def test_unum_roles_are_reserved_before_closest_to(make_state) -> None:
    # Index 8 (unum 9) is nearest the ball, but a later role names it by unum.
    state = make_state({8: (0, 0), 4: (3, 0)}, ball=(0, 0))
    plan = mapping_plan("(role p (closest_to ball))", "(role striker (unum 9))")
    assert map_roles(plan, state, PITCH) == {"p": 4, "striker": 8}


def test_mapping_can_use_earlier_roles(make_state) -> None:
    state = make_state({1: (0, 0), 2: (30, 30), 3: (28, 27)}, ball=(0, 0))
    plan = mapping_plan("(role p (closest_to ball))", "(role q (closest_to (rel p 30 28)))",
                        "(role r (closest_to q))")
    assert map_roles(plan, state, PITCH) == {"p": 1, "q": 2, "r": 3}


def test_ties_go_to_the_lowest_index(make_state) -> None:
    state = make_state({3: (5, 0), 2: (-5, 0)}, ball=(0, 0))
    assert map_roles(mapping_plan("(role p (closest_to ball))"), state, PITCH) == {"p": 2}


def test_closest_to_a_region(make_state) -> None:
    # 4 and 5 are inside the left wing; 5 is nearer its centre (0, 27.08); 3 is outside
    # but nearer the centre than 4.
    state = make_state({3: (0, 19), 4: (40, 30), 5: (-10, 26)})
    plan = mapping_plan("(role w (closest_to left_wing))", "(role v (closest_to left_wing))",
                        "(role u (closest_to left_wing))")
    assert map_roles(plan, state, PITCH) == {"w": 5, "v": 4, "u": 3}


def test_map_roles_is_none_without_enough_field_players(make_state) -> None:
    # Built directly (the loader would reject it): 11 field roles for 10 field players.
    roles = tuple(n.RoleMapping(f"r{i}", n.ClosestTo(n.Ball())) for i in range(11))
    stage = n.Stage(1, n.BoolConst(True), n.BoolConst(True), n.BoolConst(False),
                    n.BoolConst(False), (n.Action(n.ActionKind.HOLD, "r0"),))
    plan = n.Plan("too_many", n.BoolConst(True), roles, (stage,))
    assert map_roles(plan, make_state(), PITCH) is None


# --- activation ------------------------------------------------------------------------


def test_preconditions_may_use_roles(make_state) -> None:
    text = """(define (near)
      (:plan_precondition (and (ball_owner ours) (< (dist passer receiver) 10)))
      ((:agentnumber 2) (role passer (closest_to ball)) (role receiver (closest_to passer)))
      ((:stagenumber 1) (:stage_1_success true) (:action1 (pass passer receiver))))"""
    plan = compile_plan(parse_plans(text)[0], PITCH)
    near = make_state({1: (0, 0), 2: (3, 4)}, ball=(0, 0), owner=1)
    far = make_state({1: (0, 0), 2: (12, 0)}, ball=(0, 0), owner=1)
    assert roles_used(plan.plan.precondition) == {"passer", "receiver"}
    assert plan.bound is not None
    assert plan.activate(near) == {"passer": 1, "receiver": 2}
    assert plan.activate(far) is None
    near.ball_owner = 12
    assert plan.activate(near) is None


def test_active_plans(make_state) -> None:
    text = "".join(
        WRAPPER.replace("(t)", f"(t{i})").format(cond=cond, stage="true")
        for i, cond in enumerate(["(ball_in opp_half)", "(ball_in own_half)",
                                  "(player_in a left_wing)", "(ball_owner theirs)"])
    )
    plans = [compile_plan(p, PITCH) for p in parse_plans(text)]
    state = make_state({1: (10, 30)}, ball=(5, 0), owner=1)
    assert active_plans(plans, state) == [0, 2]


def test_stage_actions_resolve_to_player_indices_and_fixed_targets(make_state) -> None:
    text = """(define (r) (:plan_precondition true)
      ((:agentnumber 3) (role a (unum 2)) (role b (unum 3)) (role c (unum 4)))
      ((:stagenumber 1) (:stage_1_success true)
       (:action1 (pass a b)) (:action2 (move a (rel a 5 0)))
       (:action3 (mark c (closest_opponent_to b)))))"""
    plan = compile_plan(parse_plans(text)[0], PITCH)
    state = make_state({1: (0, 0), 2: (10, 0), 3: (0, 5), 15: (12, 1)}, ball=(0, 0))
    binding = plan.map_roles(state)
    pass_, move, mark = plan.stages[0].resolve(plan.context(state, binding))
    assert (pass_.player, pass_.receiver, pass_.target.tolist()) == (1, 2, [10, 0])
    assert (move.player, move.target.tolist()) == (1, [5, 0])
    assert (mark.player, mark.target, mark.opponent) == (3, None, 15)
    state.pos[1] = (3, 3)  # targets are copies, fixed when resolved
    assert move.target.tolist() == [5, 0]


def _argmin_rows(pts: np.ndarray, p: np.ndarray) -> int:
    d = pts - p
    return int(np.argmin(np.einsum("ij,ij->i", d, d)))


def test_nearest_is_numpys_argmin_ties_nan_and_inf_included() -> None:
    from psp_ros.plans.eval import _closest_index

    rng = np.random.default_rng(3)
    for _ in range(300):
        pts = rng.choice([-3.0, 0.0, 1.5, 2.0], size=(rng.integers(1, 12), 2))  # many ties
        p = rng.choice([-3.0, 0.0, 1.0], size=2)
        if rng.random() < 0.2:
            pts[rng.integers(len(pts))] = rng.choice([np.nan, np.inf, -np.inf])
        assert _closest_index(pts, p) == _argmin_rows(pts, p), (pts, p)
    assert _closest_index(np.full((3, 2), np.inf), np.zeros(2)) == 0
    with pytest.raises(ValueError, match="no points"):
        _closest_index(np.zeros((0, 2)), np.zeros(2))


def test_nearest_squares_distances_as_einsum_does() -> None:
    # The plain-float distances are einsum's to the bit (no fused multiply-add), on
    # values whose squares round, at several scales.
    from psp_ros.plans.eval import _closest_index

    rng = np.random.default_rng(4)
    pts = rng.uniform(-60.0, 60.0, (20000, 2)) * rng.choice([1e-8, 1e-3, 1.0, 1e3, 1e8],
                                                           size=(20000, 1))
    p = rng.uniform(-60.0, 60.0, 2)
    d = pts - p
    px, py = p.tolist()
    plain = [(x - px) * (x - px) + (y - py) * (y - py) for x, y in pts.tolist()]
    assert np.array(plain).tobytes() == np.einsum("ij,ij->i", d, d).tobytes()
    for k in range(0, 20000, 400):
        assert _closest_index(pts[k:k + 11], p) == _argmin_rows(pts[k:k + 11], p)


def test_role_maps_are_the_numpy_ones_on_match_states() -> None:
    # The role map computes in plain floats; this is the numpy algorithm it replaced
    # (nearest free field player, roles in declaration order), on real match states.
    from plan_states import match_states, pool45

    from psp_ros.plans.eval import EvalContext
    from psp_ros.sim.state import N_PER_TEAM

    plans = pool45(PITCH)

    def reference(roles, state):
        free = np.ones(N_PER_TEAM, dtype=bool)
        free[0] = False
        binding = dict(roles.fixed)
        for _, index in roles.fixed:
            free[index] = False
        ctx = EvalContext(state, roles.pitch, binding)
        for role, point_fn, region_fn in roles.nearest:
            candidates = np.flatnonzero(free)
            if candidates.size == 0:
                return None
            pts = state.pos[:N_PER_TEAM][candidates]
            if point_fn is not None:
                best = candidates[_argmin_rows(pts, point_fn(ctx))]
            else:
                shape = region_fn(ctx)
                d = pts - shape.centre
                order = np.lexsort((np.einsum("ij,ij->i", d, d), shape.distance_many(pts)))
                best = candidates[order[0]]
            binding[role] = int(best)
            free[best] = False
        return {name: binding[name] for name in roles.names}

    checked = 0
    for cycle, state in match_states("non-planning", 2):
        for plan in plans:
            assert plan.roles.map(state) == reference(plan.roles, state), (plan.name, cycle)
            checked += 1
    assert checked == 100 * len(plans)
