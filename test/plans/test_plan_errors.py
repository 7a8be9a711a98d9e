"""Load-time checks: every error kind is a PlanError at an exact file:line:column."""

from __future__ import annotations

import pytest

from psp_ros.plans import PlanError, PlanPoolError, parse_plans
from psp_ros.plans.vocabulary import PLAY_MODES, POINTS, REGIONS

# Columns are 1-based; the comments give the columns of the tokens the tests hit.
BASE = """\
(define (p)
  (:plan_precondition (ball_owner ours))
  ((:agentnumber 2)
   (role a (closest_to ball))
   (role b (unum 9)))
  ((:stagenumber 1)
   (:stage_1_success (ball_owner b))
   (:action1 (pass a b))))
"""
# line 2: '(ball_owner' at 23, 'ours' at 35       line 3: '2' at 18
# line 4: '(closest_to' at 12, 'ball' at 24       line 5: '(unum' at 12, '9' at 18
# line 6: '1' at 18      line 7: ':stage_1_success' at 5, 'b' at 34
# line 8: '(pass' at 14, 'a' at 20, 'b' at 22, its ')' at 23


def error_of(text: str) -> PlanError:
    with pytest.raises(PlanError) as info:
        parse_plans(text, "f.plan")
    return info.value


def edit(old: str, new: str, text: str = BASE) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_base_is_valid() -> None:
    assert [p.name for p in parse_plans(BASE)] == ["p"]


@pytest.mark.parametrize(("text", "where", "message"), [
    # malformed text: expected X, found Y
    pytest.param(BASE[:-2] + "\n", "f.plan:9:1",
                 "expected ')' to close the '(' at 1:1, found end of file", id="unclosed"),
    pytest.param(BASE + ")", "f.plan:9:1", "expected '(' or end of file, found ')'",
                 id="stray-paren"),
    pytest.param(edit("ours", "our$"), "f.plan:2:35",
                 "expected a number, a symbol (letters, digits, '_', '-') or a :keyword, "
                 "found 'our$'", id="bad-token"),
    pytest.param(edit("(unum 9)", "(unum 1e999)"), "f.plan:5:18",
                 "number 1e999 is out of range", id="number-range"),
    pytest.param(edit("(closest_to ball)", "(closest_to (circle ball -6))"), "f.plan:4:37",
                 "expected a radius > 0, found -6", id="negative-radius"),
    pytest.param(edit("(closest_to ball)", "(closest_to (circle ball 0))"), "f.plan:4:37",
                 "expected a radius > 0, found 0", id="zero-radius"),
    pytest.param("(plan (p))", "f.plan:1:1", "expected '(define (PLAN_NAME) ...)', "
                 "found '(plan ...)'", id="not-define"),
    pytest.param(edit("(define (p)", "(define p"), "f.plan:1:9",
                 "expected '(PLAN_NAME)', a symbol in parentheses, found symbol 'p'",
                 id="plan-name"),
    pytest.param(edit("(:action1 (pass a b))", "(pass a b)"), "f.plan:8:4",
                 "expected a stage clause '(:action1 ACTION)' or '(:stage_1_... CONDITION)', "
                 "found '(pass ...)'", id="clause-without-keyword"),
    pytest.param(edit("(:agentnumber 2)", "(:agentnumber 2.0)"), "f.plan:3:18",
                 "expected an integer (a number of roles), found number 2.0", id="integer"),
    pytest.param(edit("(ball_owner ours)", "(dist ball a)"), "f.plan:2:23",
                 "expected a condition, found the number form '(dist ...)'",
                 id="wrong-category"),
    # wrong arity
    pytest.param(edit("(unum 9)", "(unum 9 10)"), "f.plan:5:20",
                 "'unum' takes 1 argument (INTEGER), found 2", id="arity-too-many"),
    pytest.param(edit("(pass a b)", "(pass a)"), "f.plan:8:21",
                 "'pass' takes 2 arguments (ROLE ROLE_OR_POINT), found 1", id="arity-too-few"),
    pytest.param(edit("(ball_owner ours)", "(and)"), "f.plan:2:27",
                 "'and' takes at least 1 argument (CONDITION...), found 0", id="arity-variadic"),
    pytest.param(edit("(role a (closest_to ball))", "(role a)"), "f.plan:4:11",
                 "'role' takes 2 arguments (NAME FORMULA), found 1", id="arity-role"),
    # numbering and counts
    pytest.param(edit(":stage_1_success", ":stage_2_success"), "f.plan:7:5",
                 "expected ':stage_1_precondition' or ':stage_1_success' or ':stage_1_failure' "
                 "or ':stage_1_else' or ':action1' (this is stage 1), found keyword "
                 "':stage_2_success'", id="stage-number"),
    pytest.param(edit(":action1", ":action2"), "f.plan:8:5",
                 "expected ':stage_1_failure' or ':stage_1_else' or ':action1' (this is "
                 "stage 1), found keyword ':action2'", id="action-number"),
    pytest.param(edit("(:stagenumber 1)", "(:stagenumber 2)"), "f.plan:6:18",
                 "':stagenumber' is 2 but 1 stage follows", id="stagenumber"),
    pytest.param(edit("(:agentnumber 2)", "(:agentnumber 3)"), "f.plan:3:18",
                 "':agentnumber' is 3 but 2 role mappings follow", id="agentnumber"),
    pytest.param(edit("(:stage_1_success (ball_owner b))", ""), "f.plan:6:3",
                 "stage 1 has no ':stage_1_success' condition", id="no-success"),
    pytest.param(edit("\n   (:action1 (pass a b))", ""), "f.plan:7:37",
                 "expected '(:action1 ACTION)' in stage 1, found ')'", id="no-action"),
    pytest.param(edit("(:stage_1_success (ball_owner b))",
                      "(:stage_1_success (ball_owner b)) (:stage_1_precondition true)"),
                 "f.plan:7:39", "':stage_1_precondition' must come before ':stage_1_success' "
                 "(order: precondition, success, failure, else)", id="clause-order"),
    # unknown roles
    pytest.param(edit("(pass a b)", "(pass x b)"), "f.plan:8:20",
                 "unknown role 'x'; valid: a, b", id="unknown-role-action"),
    pytest.param(edit("(pass a b)", "(pass a c)"), "f.plan:8:22",
                 "unknown role or point 'c'; valid: a, b, ball, " + ", ".join(sorted(POINTS)),
                 id="unknown-receiver"),
    pytest.param(edit("(ball_owner b)", "(ball_owner c)"), "f.plan:7:34",
                 "unknown ball owner 'c'; valid: a, b, none, ours, theirs",
                 id="unknown-role-condition"),
    pytest.param(edit("(closest_to ball)", "(closest_to b)"), "f.plan:4:24",
                 "unknown point 'b' (a role may only use roles declared before it); valid: "
                 "ball, " + ", ".join(sorted(POINTS)), id="role-used-before-mapping"),
    # roles and actions
    pytest.param(edit("(role b", "(role a"), "f.plan:5:10",
                 "duplicate role 'a' (first mapped at 4:4)", id="duplicate-role"),
    pytest.param(edit("(role b", "(role ball"), "f.plan:5:10",
                 "role name 'ball' is reserved: it already names a point, a region or a ball "
                 "owner", id="reserved-role"),
    pytest.param(edit("(closest_to ball)", "(unum 9)"), "f.plan:5:12",
                 "unum 9 is already mapped to role 'a'", id="duplicate-unum"),
    pytest.param(edit("(pass a b)", "(pass a a)"), "f.plan:8:22",
                 "role 'a' cannot pass to itself", id="pass-to-self"),
    pytest.param(edit("(:action1 (pass a b))", "(:action1 (pass a b)) (:action2 (shoot b))"),
                 "f.plan:8:36", "stage 1 already plays the ball with 'pass' at 8:14; one ball "
                 "action (pass/dribble/shoot) per stage", id="two-ball-actions"),
    pytest.param(edit("(:action1 (pass a b))", "(:action1 (hold a)) (:action2 (move a ball))"),
                 "f.plan:8:34", "role 'a' already has an action in stage 1 (at 8:14); only a "
                 "pass may be followed by a move of the same role", id="two-actions"),
    pytest.param(edit("(ball_owner ours)", "(> (stage_cycles) 3)"), "f.plan:2:26",
                 "(stage_cycles) is only allowed in the conditions of a stage "
                 "(:stage_K_precondition/success/failure/else)", id="stage-cycles-outside"),
])
def test_error_location_and_message(text: str, where: str, message: str) -> None:
    err = error_of(text)
    assert f"{err.file}:{err.line}:{err.column}" == where
    assert err.message == message
    assert str(err) == f"{where}: {message}"


@pytest.mark.parametrize(("old", "new", "where", "suggestion"), [
    ("(ball_owner ours)", "(ball_ownr ours)", "f.plan:2:24", "'ball_owner'"),
    ("(ball_owner ours)", "(ball_in left_wingg)", "f.plan:2:32", "'left_wing'"),
    ("(closest_to ball)", "(closest_to bal)", "f.plan:4:24", "'ball'"),
    ("(closest_to ball)", "(closest_too ball)", "f.plan:4:13", "'closest_to'"),
    ("(pass a b)", "(passs a b)", "f.plan:8:15", "'pass'"),
    (":stage_1_success", ":stage_1_sucess", "f.plan:7:5", "':stage_1_success'"),
    (":plan_precondition", ":plan_precond", "f.plan:2:4", "':plan_precondition'"),
    ("(ball_owner ours)", "(play_mode play_onn)", "f.plan:2:34", "'play_on'"),
])
def test_unknown_names_suggest_the_closest(old: str, new: str, where: str,
                                           suggestion: str) -> None:
    err = error_of(edit(old, new))
    assert f"{err.file}:{err.line}:{err.column}" == where
    assert err.message.startswith("unknown ")
    assert f"did you mean {suggestion}?" in err.message
    assert "; valid: " in err.message


def test_unknown_region_lists_every_valid_region() -> None:
    err = error_of(edit("(ball_owner ours)", "(ball_in middle)"))
    valid = err.message.split("; valid: ")[1].split(", ")
    assert set(REGIONS) | {"rect", "tri", "circle"} == set(valid)


def test_unknown_play_mode_lists_every_mode_and_explains_the_frame() -> None:
    err = error_of(edit("(ball_owner ours)", "(play_mode kick_in_left)"))
    assert "write 'our_kick_in'" in err.message
    assert set(err.message.split("; valid: ")[1].split(", ")) == set(PLAY_MODES)


def test_a_role_named_like_a_region_is_rejected() -> None:
    err = error_of(edit("(role b", "(role left_wing"))
    assert (err.line, err.column) == (5, 10)


def test_too_many_field_players() -> None:
    roles = "".join(f"(role r{i} (closest_to ball))" for i in range(11))
    text = f"""(define (p) (:plan_precondition true)
  ((:agentnumber 11) {roles})
  ((:stagenumber 1) (:stage_1_success true) (:action1 (hold r0))))"""
    err = error_of(text)
    assert (err.line, err.column) == (2, 3)
    assert err.message == ("the roles need 11 field players but a team has 10 (the goalkeeper "
                           "is mapped only by '(unum 1)')")
    # With the goalkeeper named by (unum 1), eleven roles fit.
    assert parse_plans(text.replace("(role r10 (closest_to ball))", "(role r10 (unum 1))"))


def test_duplicate_plan_names_in_one_text() -> None:
    err = error_of(BASE + BASE)
    assert (err.line, err.column) == (9, 1)
    assert err.message == "duplicate plan name 'p' (first defined at f.plan:1:1)"


def test_every_bad_plan_of_a_text_is_reported() -> None:
    text = edit("(unum 9)", "(unum 12)") + BASE.replace("(p)", "(q)").replace("ours", "mine")
    with pytest.raises(PlanPoolError) as info:
        parse_plans(text, "f.plan")
    assert [str(e) for e in info.value.errors] == [
        "f.plan:5:18: expected a uniform number in 1..11, found 12",
        "f.plan:10:35: unknown ball owner 'mine'; valid: a, b, none, ours, theirs",
    ]
    assert str(info.value) == "\n".join(str(e) for e in info.value.errors)
    assert isinstance(info.value, PlanError)


def test_deep_nesting_is_an_error_not_a_crash() -> None:
    err = error_of("(" * 1000)
    assert err.message == "expected at most 64 nested lists, found more"
    assert (err.line, err.column) == (1, 65)
