"""docs/plan-language.md stays true: its worked examples are evaluated here in the
reference situation the page describes (positions read from its table)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from plan_states import build_state

from psp_ros.plans import compile_plan, features_of, parse_plans
from psp_ros.plans.eval import EvalContext, compile_condition, compile_number, compile_point
from psp_ros.plans.vocabulary import PLAY_MODES, POINTS, REGIONS
from psp_ros.sim.geometry import Pitch

DOC = (Path(__file__).resolve().parents[2] / "docs" / "plan-language.md").read_text()
PITCH = Pitch()
_XY = r"\((-?[\d.]+), (-?[\d.]+)\)"


def reference_state():
    rows = re.findall(rf"^\| (\d+) \| {_XY}[^|]*\| {_XY} \|$", DOC, re.M)
    assert len(rows) == 11
    players = {}
    for unum, x, y, ox, oy in rows:
        players[int(unum) - 1] = (float(x), float(y))
        players[10 + int(unum)] = (float(ox), float(oy))
    return build_state(players, ball=(20, 25), owner=6)  # unum 7 touched it last


STATE = reference_state()
WRAPPER = """(define (doc) (:plan_precondition true)
  ((:agentnumber 3) (role passer (unum 7)) (role receiver (unum 9)) (role runner (unum 11)))
  ((:stagenumber 1) (:stage_1_success {}) (:action1 (hold passer))))"""
CTX = EvalContext(STATE, PITCH, {"passer": 6, "receiver": 8, "runner": 10}, stage_cycles=12)


def worked_examples() -> list[tuple[str, str]]:
    blocks = re.findall(r"<!-- worked-examples:begin -->(.*?)<!-- worked-examples:end -->",
                        DOC, re.S)
    rows = [re.match(r"^\| `([^`]+)` \| ([^|]+) \|", line)
            for block in blocks for line in block.splitlines()]
    return [(m.group(1), m.group(2).strip()) for m in rows if m]


def evaluate(expr: str, value: str) -> object:
    if value in ("true", "false"):
        node = parse_plans(WRAPPER.format(expr))[0].stages[0].success
        return compile_condition(node, PITCH)(CTX)
    if value.startswith("("):
        node = parse_plans(WRAPPER.format(f"(< (dist {expr} ball) 0)"))[0].stages[0].success
        return compile_point(node.left.a, PITCH)(CTX)
    node = parse_plans(WRAPPER.format(f"(< {expr} 0)"))[0].stages[0].success
    return compile_number(node.left, PITCH)(CTX)


@pytest.mark.parametrize(("expr", "value"), worked_examples())
def test_worked_example(expr: str, value: str) -> None:
    got = evaluate(expr, value)
    if value in ("true", "false"):
        assert got is (value == "true")
    elif value.startswith("("):
        expected = [float(v) for v in re.fullmatch(_XY, value).groups()]
        assert np.allclose(got, expected, atol=5e-4)
    else:
        assert got == pytest.approx(float(value), abs=5e-4)


def test_the_page_has_worked_examples_for_the_vocabulary() -> None:
    heads = {re.match(r"\(?([^\s()]+)", expr).group(1) for expr, _ in worked_examples()}
    assert {"and", "or", "not", "ball_in", "ball_owner", "player_in", "<", "<=", ">", ">=",
            "play_mode", "dist", "opponents_in", "teammates_in", "x", "y", "ball_x",
            "ball_y", "stage_cycles", "point", "rel", "toward", "closest_opponent_to",
            "ball", "true"} <= heads


def test_every_name_is_documented() -> None:
    for name in [*POINTS, *REGIONS, *PLAY_MODES]:
        assert f"`{name}`" in DOC, name


def test_role_mapping_example() -> None:
    text = """(define (m) (:plan_precondition true)
      ((:agentnumber 4) (role passer (closest_to ball))
       (role receiver (closest_to (point 30 -20))) (role striker (unum 9))
       (role winger (closest_to left_wing)))
      ((:stagenumber 1) (:stage_1_success true) (:action1 (hold passer))))"""
    binding = compile_plan(parse_plans(text)[0], PITCH).map_roles(STATE)
    unums = {role: index + 1 for role, index in binding.items()}
    assert unums == {"passer": 7, "receiver": 10, "striker": 9, "winger": 11}


def test_action_examples() -> None:
    text = WRAPPER.replace("(:action1 (hold passer))", "(:action1 (pass passer receiver))"
                           " (:action2 (move runner (rel runner 10 0)))")
    plan = compile_plan(parse_plans(text.format("true"))[0], PITCH)
    pass_, move = plan.stages[0].resolve(CTX)
    assert (pass_.player, pass_.target.tolist(), pass_.receiver) == (6, [35, 10], 8)
    assert (move.player, move.target.tolist()) == (10, [40, 30])
    mark_text = WRAPPER.replace("(hold passer)", "(mark runner (closest_opponent_to receiver))")
    mark = compile_plan(parse_plans(mark_text.format("true"))[0], PITCH).stages[0].resolve(CTX)
    assert (mark[0].player, mark[0].opponent) == (10, 12)


def test_feature_example() -> None:
    text = """(define (one_two) (:plan_precondition true)
      ((:agentnumber 2) (role passer (unum 7)) (role wall (unum 9)))
      ((:stagenumber 2) (:stage_1_success true)
       (:action1 (pass passer wall)) (:action2 (move passer (point 40 20))))
      ((:stage_2_success true) (:action1 (pass wall passer))))"""
    f = features_of(compile_plan(parse_plans(text)[0], PITCH), STATE)
    assert np.round(f, 4).tolist() == [0.5882, 0.0, 0.1985]
    assert "f1 = 20/34 = 0.588" in DOC
    assert "f2 = 0 (the ball\nnever goes right of y = 0); f3 = (41.003 − 20.156)/105 = 0.199" in DOC
