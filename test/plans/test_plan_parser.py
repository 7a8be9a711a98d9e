"""Parser happy paths: the structure of Fig. 2 into the typed AST, and back to text."""

from __future__ import annotations

from pathlib import Path

import pytest

from psp_ros.plans import ActionKind, format_plan, load_plan_file, parse_plans
from psp_ros.plans import nodes as n
from psp_ros.plans.sexpr import TokenKind, tokenize

EXAMPLES = Path(__file__).resolve().parents[2] / "config" / "plans" / "examples"

TWO_PLANS = """\
; a comment line
(define (first)                      ; a trailing comment
  (:plan_precondition (and (ball_owner ours) (> (ball_x) -10.5)))
  ((:agentnumber 2)
   (role passer (closest_to ball))
   (role runner (closest_to (point 30 -20))))
  ((:stagenumber 2)
   (:stage_1_precondition true)
   (:stage_1_success (ball_owner runner))
   (:stage_1_failure (ball_owner theirs))
   (:stage_1_else (> (stage_cycles) 30))
   (:action1 (pass passer runner))
   (:action2 (move passer (rel passer 10 0))))
  ((:stage_2_success (play_mode we_scored))
   (:action1 (shoot runner)))
  (:effect (play_mode we_scored)))

(define (second)
  (:plan_precondition false)
  ((:agentnumber 1) (role striker (unum 9)))
  ((:stagenumber 1)
   (:stage_1_success true)
   (:action1 (dribble striker (toward striker opp_goal 5)))))
"""


def test_tokens_carry_kind_value_and_location() -> None:
    toks = tokenize("(a :kw -3 2.5e1 .5)\n  <=", "f.plan")
    kinds = [t.kind for t in toks]
    assert kinds == [TokenKind.LPAREN, TokenKind.SYMBOL, TokenKind.KEYWORD, TokenKind.NUMBER,
                     TokenKind.NUMBER, TokenKind.NUMBER, TokenKind.RPAREN, TokenKind.SYMBOL,
                     TokenKind.EOF]
    assert [t.value for t in toks if t.kind is TokenKind.NUMBER] == [-3.0, 25.0, 0.5]
    assert [t.is_int for t in toks if t.kind is TokenKind.NUMBER] == [True, False, False]
    assert (toks[3].loc.line, toks[3].loc.column) == (1, 8)
    assert (toks[7].loc.line, toks[7].loc.column, toks[7].text) == (2, 3, "<=")


def test_two_plans_in_one_text() -> None:
    first, second = parse_plans(TWO_PLANS, "two.plan")
    assert (first.name, second.name) == ("first", "second")
    assert first.precondition == n.And((
        n.BallOwner("ours"), n.Compare(">", n.Coord("x", n.Ball()), n.Num(-10.5))))
    assert first.role_names == ("passer", "runner")
    assert first.roles[1].formula == n.ClosestTo(n.XY(n.Num(30), n.Num(-20)))
    assert second.roles[0].formula == n.Unum(9)
    assert len(first.stages) == 2 and [s.index for s in first.stages] == [1, 2]
    assert first.effect == n.PlayModeIs(("we_scored",))
    assert second.effect is None


def test_stage_clauses_and_actions() -> None:
    first = parse_plans(TWO_PLANS)[0]
    s1, s2 = first.stages
    assert s1.precondition == n.BoolConst(True)
    assert s1.success == n.BallOwner("runner")
    assert s1.failure == n.BallOwner("theirs")
    assert s1.else_ == n.Compare(">", n.StageCycles(), n.Num(30))
    pass_, move = s1.actions
    assert pass_ == n.Action(ActionKind.PASS, "passer", n.RolePos("runner"), receiver="runner")
    assert move == n.Action(ActionKind.MOVE, "passer",
                            n.Rel(n.RolePos("passer"), n.Num(10), n.Num(0)))
    # Omitted clauses default to: precondition true, failure false, else false.
    assert (s2.precondition, s2.failure, s2.else_) == (
        n.BoolConst(True), n.BoolConst(False), n.BoolConst(False))
    # (shoot ROLE) aims at the opponent goal centre.
    assert s2.actions[0] == n.Action(ActionKind.SHOOT, "runner", n.NamedPoint("opp_goal"))


def test_every_node_keeps_its_source_location() -> None:
    first = parse_plans(TWO_PLANS, "two.plan")[0]
    assert str(first.loc) == "two.plan:2:1"
    assert str(first.precondition.loc) == "two.plan:3:23"
    assert str(first.roles[0].loc) == "two.plan:5:4"
    assert str(first.stages[0].loc) == "two.plan:7:3"
    assert str(first.stages[1].loc) == "two.plan:14:3"
    action = first.stages[0].actions[1]
    assert str(action.loc) == "two.plan:13:14"
    assert str(action.target.loc) == "two.plan:13:27"
    assert str(action.target.dx.loc) == "two.plan:13:39"


def test_pass_to_a_point_and_mark_and_sugar() -> None:
    text = """(define (p) (:plan_precondition (< (x ball) 3))
      ((:agentnumber 2) (role a (closest_to ball)) (role b (closest_to left_wing)))
      ((:stagenumber 1) (:stage_1_success true)
       (:action1 (pass a (point 10 (y b))))
       (:action2 (mark b (closest_opponent_to a)))))"""
    plan = parse_plans(text)[0]
    # (x ball) and (ball_x) are the same node.
    assert plan.precondition == n.Compare("<", n.Coord("x", n.Ball()), n.Num(3))
    assert plan.roles[1].formula == n.ClosestTo(n.NamedRegion("left_wing"))
    pass_, mark = plan.stages[0].actions
    assert pass_.receiver is None
    assert pass_.target == n.XY(n.Num(10), n.Coord("y", n.RolePos("b")))
    assert mark.opponent == n.ClosestOpponent(n.RolePos("a"))


def test_pass_and_go_is_allowed() -> None:
    plan = parse_plans(TWO_PLANS)[0]
    assert [(a.kind, a.role) for a in plan.stages[0].actions] == [
        (ActionKind.PASS, "passer"), (ActionKind.MOVE, "passer")]


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.plan")), ids=lambda p: p.name)
def test_examples_load_and_round_trip_through_the_printer(path: Path) -> None:
    plans = load_plan_file(path)
    assert plans
    for plan in plans:
        again = parse_plans(format_plan(plan))
        assert again == [plan]


def test_examples_use_most_of_the_vocabulary() -> None:
    from psp_ros.plans.eval import iter_nodes

    kinds, conditions = set(), set()
    for path in EXAMPLES.glob("*.plan"):
        for plan in load_plan_file(path):
            for node in iter_nodes(plan):
                conditions.add(type(node).__name__)
                if isinstance(node, n.Action):
                    kinds.add(node.kind)
    assert kinds == set(ActionKind)
    assert {"And", "Or", "Not", "BallIn", "BallOwner", "PlayerIn", "Compare", "PlayModeIs",
            "Dist", "CountIn", "StageCycles", "Coord", "Rel", "Toward", "ClosestOpponent",
            "XY", "NamedPoint", "NamedRegion", "Rect", "Tri", "Circle", "Unum",
            "ClosestTo"} <= conditions
