"""Recursive-descent parser: S-expressions (sexpr.py) -> typed plans (nodes.py).

All load-time checks live here: form names and arities, names of places, play modes
and roles, the stage/action numbering, ``:agentnumber``/``:stagenumber`` against
what follows, one action per role and stage (a pass may be followed by a move: "pass
and go"), at most one ball action per stage, the number of field players, and where
``(stage_cycles)`` may appear. A problem raises :class:`PlanError` at the exact
token; within one text every ``(define ...)`` is checked on its own so that all bad
plans are reported together.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from psp_ros.config import plural
from psp_ros.plans import nodes as n
from psp_ros.plans.errors import PlanError, SourceLoc, raise_collected, unknown_name
from psp_ros.plans.sexpr import SAtom, SExpr, SList, Token, TokenKind, read
from psp_ros.plans.vocabulary import OWNER_SIDES, PLAY_MODES, POINTS, REGIONS, play_mode_hint
from psp_ros.sim.state import N_PER_TEAM

#: Field players available to role mapping: everyone but the goalkeeper (unum 1).
FIELD_PLAYERS = N_PER_TEAM - 1

#: Words a role may not be named: they already mean a point, a region or a ball owner.
RESERVED_ROLE_NAMES = frozenset({"ball", *POINTS, *REGIONS, *OWNER_SIDES})

_STAGE_KW = re.compile(r":stage_(\d{1,6})_(precondition|success|failure|else)")
_ACTION_KW = re.compile(r":action(\d{1,6})")
_CLAUSES = ("precondition", "success", "failure", "else")
_PLAIN_KEYWORDS = (":plan_precondition", ":agentnumber", ":stagenumber", ":effect")


@dataclass(frozen=True, slots=True)
class _Form:
    """One named form of a category: its argument signature (for arity and messages)."""

    signature: str  # e.g. "POINT NUMBER", "CONDITION...", "ROLE [POINT]"
    build: Callable[[SList, tuple[SExpr, ...]], object]

    def arity(self) -> tuple[int, int | None]:
        words = self.signature.split()
        required = sum(1 for w in words if not w.startswith("["))
        variadic = any(w.endswith("...") for w in words)
        return required, None if variadic else len(words)


def _a(word: str) -> str:
    return f"an {word}" if word[0] in "aeiou" else f"a {word}"


def _follow(count: int, word: str) -> str:
    return f"1 {word} follows" if count == 1 else f"{count} {word}s follow"


def _is_keyword(tok: Token | None, text: str) -> bool:
    return tok is not None and tok.kind is TokenKind.KEYWORD and tok.text == text


def _known_keyword(text: str) -> bool:
    return text in _PLAIN_KEYWORDS or bool(_STAGE_KW.fullmatch(text) or _ACTION_KW.fullmatch(text))


def _keyword_error(tok: Token, expected: Sequence[str]) -> PlanError:
    """A keyword out of place (known) or misspelt (unknown: suggest and list)."""
    if _known_keyword(tok.text):
        return PlanError(f"expected {' or '.join(map(repr, expected))}, found {tok.describe()}",
                         tok.loc)
    return PlanError(unknown_name("keyword", tok.text, expected), tok.loc)


def _expected(what: str, x: SExpr) -> PlanError:
    return PlanError(f"expected {what}, found {x.describe()}", x.loc)


class _PlanBuilder:
    """Builds one ``(define ...)`` form; holds the plan's roles while doing so."""

    def __init__(self, form: SExpr) -> None:
        self.form = form
        self.roles: dict[str, n.RoleMapping] = {}
        self.declared: frozenset[str] = frozenset()  # every role name the plan declares
        self.visible: tuple[str, ...] = ()  # roles a reference may name here
        self.stage_condition = False  # (stage_cycles) allowed?
        self.conditions = self._table({
            "and": ("CONDITION...", lambda lst, a: n.And(
                self._all(self.condition, a), loc=lst.loc)),
            "or": ("CONDITION...", lambda lst, a: n.Or(
                self._all(self.condition, a), loc=lst.loc)),
            "not": ("CONDITION", lambda lst, a: n.Not(self.condition(a[0]), loc=lst.loc)),
            "ball_in": ("REGION", lambda lst, a: n.BallIn(self.region(a[0]), loc=lst.loc)),
            "ball_owner": ("OWNER", self._ball_owner),
            "player_in": ("ROLE REGION", lambda lst, a: n.PlayerIn(
                self.role_ref(a[0]), self.region(a[1]), loc=lst.loc)),
            "play_mode": ("MODE...", self._play_mode),
            **{op: ("NUMBER NUMBER", self._compare) for op in ("<", "<=", ">", ">=")},
        })
        self.numbers = self._table({
            "dist": ("POINT POINT", lambda lst, a: n.Dist(
                self.point(a[0]), self.point(a[1]), loc=lst.loc)),
            "opponents_in": ("REGION", lambda lst, a: n.CountIn(
                "opponents", self.region(a[0]), loc=lst.loc)),
            "teammates_in": ("REGION", lambda lst, a: n.CountIn(
                "teammates", self.region(a[0]), loc=lst.loc)),
            "x": ("POINT", lambda lst, a: n.Coord("x", self.point(a[0]), loc=lst.loc)),
            "y": ("POINT", lambda lst, a: n.Coord("y", self.point(a[0]), loc=lst.loc)),
            "ball_x": ("", lambda lst, a: n.Coord("x", n.Ball(loc=lst.loc), loc=lst.loc)),
            "ball_y": ("", lambda lst, a: n.Coord("y", n.Ball(loc=lst.loc), loc=lst.loc)),
            "stage_cycles": ("", self._stage_cycles),
        })
        self.points = self._table({
            "point": ("NUMBER NUMBER", lambda lst, a: n.XY(
                self.number(a[0]), self.number(a[1]), loc=lst.loc)),
            "rel": ("POINT NUMBER NUMBER", lambda lst, a: n.Rel(
                self.point(a[0]), self.number(a[1]), self.number(a[2]), loc=lst.loc)),
            "toward": ("POINT POINT NUMBER", lambda lst, a: n.Toward(
                self.point(a[0]), self.point(a[1]), self.number(a[2]), loc=lst.loc)),
            "closest_opponent_to": ("POINT", self._closest_opponent),
        })
        self.regions = self._table({
            "rect": ("NUMBER NUMBER NUMBER NUMBER", lambda lst, a: n.Rect(
                *self._all(self.number, a), loc=lst.loc)),
            "tri": ("POINT POINT POINT", lambda lst, a: n.Tri(
                *self._all(self.point, a), loc=lst.loc)),
            "circle": ("POINT NUMBER", lambda lst, a: n.Circle(
                self.point(a[0]), self._radius(a[1]), loc=lst.loc)),
        })
        self.mappings = self._table({
            "closest_to": ("POINT_OR_REGION", lambda lst, a: n.ClosestTo(
                self.point_or_region(a[0]), loc=lst.loc)),
            "unum": ("INTEGER", lambda lst, a: n.Unum(
                self.integer(a[0], 1, N_PER_TEAM, "a uniform number"), loc=lst.loc)),
        })
        self.actions = self._table({
            "pass": ("ROLE ROLE_OR_POINT", self._pass),
            "dribble": ("ROLE POINT", self._to_point(n.ActionKind.DRIBBLE)),
            "shoot": ("ROLE [POINT]", self._shoot),
            "move": ("ROLE POINT", self._to_point(n.ActionKind.MOVE)),
            "hold": ("ROLE", self._role_only(n.ActionKind.HOLD)),
            "intercept": ("ROLE", self._role_only(n.ActionKind.INTERCEPT)),
            "mark": ("ROLE OPPONENT", lambda lst, a: n.Action(
                n.ActionKind.MARK, self.role_ref(a[0]), opponent=self.opponent(a[1]),
                loc=lst.loc)),
        })
        self.opponents = self._table({"closest_opponent_to": ("POINT", self._closest_opponent)})
        self.categories = {
            "condition": self.conditions, "number": self.numbers, "point": self.points,
            "region": self.regions, "role mapping": self.mappings, "action": self.actions,
        }

    @staticmethod
    def _table(specs: dict[str, tuple[str, Callable[[SList, tuple[SExpr, ...]], object]]]
               ) -> dict[str, _Form]:
        return {name: _Form(sig, fn) for name, (sig, fn) in specs.items()}

    @staticmethod
    def _all(fn: Callable[[SExpr], object], args: Iterable[SExpr]) -> tuple:
        return tuple(fn(a) for a in args)

    # --- generic form dispatch ---------------------------------------------------------

    def _apply(self, x: SList, category: str, table: dict[str, _Form]) -> object:
        head = x.head
        if head is None or head.kind is not TokenKind.SYMBOL:
            raise _expected(f"the name of {_a(category)} form", x.items[0] if x.items else x)
        form = table.get(head.text)
        if form is None:
            for other, other_table in self.categories.items():
                if head.text in other_table and other != category:
                    raise PlanError(f"expected {_a(category)}, found the {other} form "
                                    f"'({head.text} ...)'", x.loc)
            hint = ""
            if category == "condition" and (head.text in PLAY_MODES or play_mode_hint(head.text)):
                hint = " (a play mode? write '(play_mode NAME)')"
            raise PlanError(unknown_name(f"{category} form", head.text, table, hint), head.loc)
        args = x.items[1:]
        low, high = form.arity()
        if len(args) < low or (high is not None and len(args) > high):
            wanted = form.signature or "no arguments"
            count = (f"at least {plural(low, 'argument')}" if high is None
                     else plural(low, "argument") if low == high
                     else f"{low} to {high} arguments")
            where = x.end if len(args) < low else args[high].loc
            raise PlanError(f"'{head.text}' takes {count} ({wanted}), found {len(args)}", where)
        return form.build(x, args)

    # --- categories --------------------------------------------------------------------

    def condition(self, x: SExpr) -> n.Condition:
        if isinstance(x, SList):
            return self._apply(x, "condition", self.conditions)
        tok = x.token
        if tok.kind is TokenKind.SYMBOL and tok.text in ("true", "false"):
            return n.BoolConst(tok.text == "true", loc=tok.loc)
        if tok.kind is TokenKind.SYMBOL:
            valid = ["true", "false", *self.conditions]
            raise PlanError(unknown_name("condition", tok.text, valid), tok.loc)
        raise _expected("a condition", x)

    def number(self, x: SExpr) -> n.NumExpr:
        if isinstance(x, SList):
            return self._apply(x, "number", self.numbers)
        tok = x.token
        if tok.kind is TokenKind.NUMBER:
            return n.Num(tok.value, loc=tok.loc)
        if tok.kind is TokenKind.SYMBOL and tok.text in self.numbers:
            form = f"({tok.text})" if not self.numbers[tok.text].signature else f"({tok.text} ...)"
            raise PlanError(f"expected a number, found symbol {tok.text!r} "
                            f"(write the form in parentheses: '{form}')", tok.loc)
        raise _expected("a number", x)

    def point(self, x: SExpr) -> n.Point:
        if isinstance(x, SList):
            return self._apply(x, "point", self.points)
        tok = x.token
        if tok.kind is not TokenKind.SYMBOL:
            raise _expected("a point", x)
        if tok.text == "ball":
            return n.Ball(loc=tok.loc)
        if tok.text in POINTS:
            return n.NamedPoint(tok.text, loc=tok.loc)
        if tok.text in self.visible:
            return n.RolePos(tok.text, loc=tok.loc)
        hint = " (it is a region, not a point)" if tok.text in REGIONS else self._later(tok.text)
        valid = ["ball", *POINTS, *self.visible]
        raise PlanError(unknown_name("point", tok.text, valid, hint), tok.loc)

    def region(self, x: SExpr) -> n.Region:
        if isinstance(x, SList):
            return self._apply(x, "region", self.regions)
        tok = x.token
        if tok.kind is not TokenKind.SYMBOL:
            raise _expected("a region", x)
        if tok.text in REGIONS:
            return n.NamedRegion(tok.text, loc=tok.loc)
        hint = (" (it is a point; use (circle POINT R) for an area around it)"
                if tok.text in POINTS or tok.text == "ball" or tok.text in self.visible else "")
        valid = [*REGIONS, *self.regions]
        raise PlanError(unknown_name("region", tok.text, valid, hint), tok.loc)

    def point_or_region(self, x: SExpr) -> n.Point | n.Region:
        if isinstance(x, SAtom) and x.token.text in REGIONS:
            return self.region(x)
        if isinstance(x, SList) and x.head is not None and x.head.text in self.regions:
            return self.region(x)
        return self.point(x)

    def role_ref(self, x: SExpr) -> str:
        if not (isinstance(x, SAtom) and x.token.kind is TokenKind.SYMBOL):
            raise _expected("a role name", x)
        name = x.token.text
        if name not in self.visible:
            if not self.visible:
                raise PlanError(f"unknown role {name!r}: no role is mapped yet here"
                                f"{self._later(name)}", x.loc)
            raise PlanError(unknown_name("role", name, self.visible, self._later(name)), x.loc)
        return name

    def opponent(self, x: SExpr) -> n.ClosestOpponent:
        if isinstance(x, SList):
            return self._apply(x, "opponent", self.opponents)
        raise _expected("an opponent '(closest_opponent_to POINT)'", x)

    def _radius(self, x: SExpr) -> n.NumExpr:
        """A circle's radius: a number, which when written out must be > 0 (a computed
        one is the plan's to get right)."""
        r = self.number(x)
        if isinstance(r, n.Num) and not r.value > 0:
            raise PlanError(f"expected a radius > 0, found {x.token.text}", x.loc)
        return r

    def integer(self, x: SExpr, low: int, high: int | None, what: str) -> int:
        if not (isinstance(x, SAtom) and x.token.kind is TokenKind.NUMBER and x.token.is_int):
            raise _expected(f"an integer ({what})", x)
        value = int(x.token.value)
        if value < low or (high is not None and value > high):
            bound = f"{low}..{high}" if high is not None else f">= {low}"
            raise PlanError(f"expected {what} in {bound}, found {x.token.text}", x.loc)
        return value

    def _later(self, name: str) -> str:
        if name in self.declared and name not in self.visible:
            return " (a role may only use roles declared before it)"
        return ""

    # --- form builders -----------------------------------------------------------------

    def _ball_owner(self, lst: SList, args: tuple[SExpr, ...]) -> n.BallOwner:
        x = args[0]
        if isinstance(x, SAtom) and x.token.kind is TokenKind.SYMBOL:
            if x.token.text in OWNER_SIDES:
                return n.BallOwner(x.token.text, loc=lst.loc)
            if x.token.text in self.visible:
                return n.BallOwner(x.token.text, loc=lst.loc)
            valid = [*OWNER_SIDES, *self.visible]
            raise PlanError(unknown_name("ball owner", x.token.text, valid), x.loc)
        raise _expected("ours, theirs, none or a role name", x)

    def _play_mode(self, lst: SList, args: tuple[SExpr, ...]) -> n.PlayModeIs:
        modes = []
        for x in args:
            if not (isinstance(x, SAtom) and x.token.kind is TokenKind.SYMBOL):
                raise _expected("a play mode name", x)
            if x.token.text not in PLAY_MODES:
                hint = play_mode_hint(x.token.text)
                raise PlanError(unknown_name("play mode", x.token.text, PLAY_MODES, hint), x.loc)
            modes.append(x.token.text)
        return n.PlayModeIs(tuple(modes), loc=lst.loc)

    def _compare(self, lst: SList, args: tuple[SExpr, ...]) -> n.Compare:
        op = lst.head.text
        return n.Compare(op, self.number(args[0]), self.number(args[1]), loc=lst.loc)

    def _stage_cycles(self, lst: SList, args: tuple[SExpr, ...]) -> n.StageCycles:
        if not self.stage_condition:
            raise PlanError("(stage_cycles) is only allowed in the conditions of a stage "
                            "(:stage_K_precondition/success/failure/else)", lst.loc)
        return n.StageCycles(loc=lst.loc)

    def _closest_opponent(self, lst: SList, args: tuple[SExpr, ...]) -> n.ClosestOpponent:
        return n.ClosestOpponent(self.point(args[0]), loc=lst.loc)

    def _pass(self, lst: SList, args: tuple[SExpr, ...]) -> n.Action:
        passer = self.role_ref(args[0])
        to = args[1]
        if isinstance(to, SAtom) and to.token.text in self.visible:
            if to.token.text == passer:
                raise PlanError(f"role {passer!r} cannot pass to itself", to.loc)
            target = n.RolePos(to.token.text, loc=to.loc)
            return n.Action(n.ActionKind.PASS, passer, target, receiver=to.token.text,
                            loc=lst.loc)
        if (isinstance(to, SAtom) and to.token.kind is TokenKind.SYMBOL
                and to.token.text != "ball" and to.token.text not in POINTS):
            valid = [*self.visible, "ball", *POINTS]
            raise PlanError(unknown_name("role or point", to.token.text, valid), to.loc)
        return n.Action(n.ActionKind.PASS, passer, self.point(to), loc=lst.loc)

    def _shoot(self, lst: SList, args: tuple[SExpr, ...]) -> n.Action:
        role = self.role_ref(args[0])
        target = self.point(args[1]) if len(args) > 1 else n.NamedPoint("opp_goal", loc=lst.loc)
        return n.Action(n.ActionKind.SHOOT, role, target, loc=lst.loc)

    def _to_point(self, kind: n.ActionKind) -> Callable[[SList, tuple[SExpr, ...]], n.Action]:
        def build(lst: SList, args: tuple[SExpr, ...]) -> n.Action:
            return n.Action(kind, self.role_ref(args[0]), self.point(args[1]), loc=lst.loc)
        return build

    def _role_only(self, kind: n.ActionKind) -> Callable[[SList, tuple[SExpr, ...]], n.Action]:
        def build(lst: SList, args: tuple[SExpr, ...]) -> n.Action:
            return n.Action(kind, self.role_ref(args[0]), loc=lst.loc)
        return build

    # --- plan structure ----------------------------------------------------------------

    @staticmethod
    def _item(lst: SList, i: int, what: str) -> SExpr:
        if i < len(lst.items):
            return lst.items[i]
        raise PlanError(f"expected {what}, found ')'", lst.end)

    def _clause(self, x: SExpr, keyword: str, what: str) -> tuple[SList, SExpr]:
        """``(KEYWORD VALUE)``: returns the list and its single value."""
        if not isinstance(x, SList):
            raise _expected(f"'({keyword} {what})'", x)
        head = x.head
        if head is None or head.kind is not TokenKind.KEYWORD:
            raise _expected(f"'({keyword} {what})'", x)
        if head.text != keyword:
            raise _keyword_error(head, [keyword])
        if len(x.items) != 2:
            where = x.end if len(x.items) < 2 else x.items[2].loc
            raise PlanError(f"'{keyword}' takes exactly one {what}, found {len(x.items) - 1}",
                            where)
        return x, x.items[1]

    def build(self) -> n.Plan:
        form = self.form
        head = form.head if isinstance(form, SList) else None
        if not isinstance(form, SList) or head is None or head.text != "define":
            raise _expected("'(define (PLAN_NAME) ...)'", form)
        name_part = self._item(form, 1, "'(PLAN_NAME)'")
        if not (isinstance(name_part, SList) and len(name_part.items) == 1
                and name_part.head is not None and name_part.head.kind is TokenKind.SYMBOL):
            raise _expected("'(PLAN_NAME)', a symbol in parentheses", name_part)
        name = name_part.head.text

        pre_clause = self._item(form, 2, "'(:plan_precondition CONDITION)'")
        roles_group = self._item(form, 3, "the roles '((:agentnumber N) (role NAME ...) ...)'")
        self._roles(roles_group)
        self.visible = tuple(self.roles)
        precondition = self.condition(self._clause(pre_clause, ":plan_precondition",
                                                   "CONDITION")[1])

        stages: list[n.Stage] = []
        stage_count: SAtom | None = None
        effect: n.Condition | None = None
        rest = form.items[4:]
        if not rest:
            raise PlanError("expected the stages '((:stagenumber M) (:stage_1_success ...) "
                            "(:action1 ...) ...)', found ')'", form.end)
        for i, x in enumerate(rest):
            if isinstance(x, SList) and _is_keyword(x.head, ":effect") and stages:
                if i != len(rest) - 1:
                    raise _expected("')' closing the plan after ':effect'", rest[i + 1])
                effect = self.condition(self._clause(x, ":effect", "CONDITION")[1])
            elif isinstance(x, SList) and x.items and isinstance(x.items[0], SList):
                stage, count = self._stage(x, len(stages) + 1)
                stages.append(stage)
                stage_count = stage_count or count
            else:
                what = ("the stages '((:stagenumber M) ...)'" if not stages else
                        f"stage {len(stages) + 1} '((:stage_{len(stages) + 1}_precondition ...) "
                        f"...)' or '(:effect CONDITION)'")
                raise _expected(what, x)
        assert stage_count is not None  # the first stage group always has one
        if int(stage_count.token.value) != len(stages):
            raise PlanError(f"':stagenumber' is {stage_count.token.text} but "
                            f"{_follow(len(stages), 'stage')}", stage_count.loc)
        return n.Plan(name, precondition, tuple(self.roles.values()), tuple(stages), effect,
                      loc=form.loc)

    def _roles(self, group: SExpr) -> None:
        if not (isinstance(group, SList) and group.items):
            raise _expected("the roles '((:agentnumber N) (role NAME ...) ...)'", group)
        _, count_x = self._clause(group.items[0], ":agentnumber", "INTEGER")
        count = self.integer(count_x, 1, N_PER_TEAM, "a number of roles")
        unums: dict[int, str] = {}
        self.declared = frozenset(
            x.items[1].token.text for x in group.items[1:]
            if isinstance(x, SList) and len(x.items) > 1 and isinstance(x.items[1], SAtom)
        )
        for x in group.items[1:]:
            if not (isinstance(x, SList) and x.head is not None and x.head.text == "role"):
                raise _expected("a role '(role NAME (closest_to ...) | (unum N))'", x)
            if len(x.items) != 3:
                where = x.end if len(x.items) < 3 else x.items[3].loc
                raise PlanError(f"'role' takes 2 arguments (NAME FORMULA), found "
                                f"{len(x.items) - 1}", where)
            name_x = x.items[1]
            if not (isinstance(name_x, SAtom) and name_x.token.kind is TokenKind.SYMBOL):
                raise _expected("a role name", name_x)
            name = name_x.token.text
            if name in RESERVED_ROLE_NAMES:
                raise PlanError(f"role name {name!r} is reserved: it already names a point, "
                                f"a region or a ball owner", name_x.loc)
            if name in self.roles:
                first = self.roles[name].loc
                raise PlanError(f"duplicate role {name!r} (first mapped at "
                                f"{first.line}:{first.column})", name_x.loc)
            self.visible = tuple(self.roles)
            formula_x = x.items[2]
            if not isinstance(formula_x, SList):
                raise _expected("a role mapping '(closest_to ...)' or '(unum N)'", formula_x)
            formula = self._apply(formula_x, "role mapping", self.mappings)
            if isinstance(formula, n.Unum):
                if formula.number in unums:
                    raise PlanError(f"unum {formula.number} is already mapped to role "
                                    f"{unums[formula.number]!r}", formula_x.loc)
                unums[formula.number] = name
            self.roles[name] = n.RoleMapping(name, formula, loc=x.loc)
        if count != len(self.roles):
            raise PlanError(f"':agentnumber' is {count} but "
                            f"{_follow(len(self.roles), 'role mapping')}", count_x.loc)
        field_roles = len(self.roles) - (1 if 1 in unums else 0)
        if field_roles > FIELD_PLAYERS:
            raise PlanError(f"the roles need {field_roles} field players but a team has "
                            f"{FIELD_PLAYERS} (the goalkeeper is mapped only by '(unum 1)')",
                            group.loc)

    def _stage(self, group: SList, k: int) -> tuple[n.Stage, SAtom | None]:
        items = list(group.items)
        count: SAtom | None = None
        if k == 1:
            _, count_x = self._clause(items.pop(0), ":stagenumber", "INTEGER")
            self.integer(count_x, 1, None, "a number of stages")
            assert isinstance(count_x, SAtom)  # integer() accepted it
            count = count_x
        conditions: dict[str, n.Condition] = {}
        actions: list[n.Action] = []
        acting: dict[str, n.Action] = {}
        ball_action: n.Action | None = None
        for x in items:
            head = x.head if isinstance(x, SList) else None
            done = max((_CLAUSES.index(c) + 1 for c in conditions), default=0)
            still = _CLAUSES[done:] if not actions else ()
            expected = [f":stage_{k}_{c}" for c in still] + [f":action{len(actions) + 1}"]
            if head is None or head.kind is not TokenKind.KEYWORD:
                raise _expected(f"a stage clause '({expected[-1]} ACTION)' or "
                                f"'(:stage_{k}_... CONDITION)'", x)
            assert isinstance(x, SList)
            stage_kw = _STAGE_KW.fullmatch(head.text)
            action_kw = _ACTION_KW.fullmatch(head.text)
            if stage_kw and int(stage_kw.group(1)) == k and not actions:
                clause = stage_kw.group(2)
                if clause in conditions:
                    raise PlanError(f"duplicate {head.text!r} in stage {k}", head.loc)
                later = [c for c in conditions if _CLAUSES.index(c) > _CLAUSES.index(clause)]
                if later:
                    raise PlanError(f"{head.text!r} must come before ':stage_{k}_{later[0]}' "
                                    f"(order: precondition, success, failure, else)", head.loc)
                self.stage_condition = True
                try:
                    conditions[clause] = self.condition(self._clause(x, head.text,
                                                                     "CONDITION")[1])
                finally:
                    self.stage_condition = False
            elif action_kw and int(action_kw.group(1)) == len(actions) + 1:
                _, action_x = self._clause(x, head.text, "ACTION")
                if not isinstance(action_x, SList):
                    raise _expected("an action '(pass ...)', '(move ...)', ...", action_x)
                action: n.Action = self._apply(action_x, "action", self.actions)
                earlier = acting.get(action.role)
                pass_and_go = (earlier is not None and earlier.kind is n.ActionKind.PASS
                               and action.kind is n.ActionKind.MOVE)
                if earlier is not None and not pass_and_go:
                    raise PlanError(f"role {action.role!r} already has an action in stage {k} "
                                    f"(at {earlier.loc.line}:{earlier.loc.column}); only a "
                                    f"pass may be followed by a move of the same role",
                                    action_x.loc)
                if action.kind.moves_ball:
                    if ball_action is not None:
                        raise PlanError(f"stage {k} already plays the ball with "
                                        f"'{ball_action.kind.value}' at {ball_action.loc.line}:"
                                        f"{ball_action.loc.column}; one ball action "
                                        f"(pass/dribble/shoot) per stage", action_x.loc)
                    ball_action = action
                acting[action.role] = action
                actions.append(action)
            elif stage_kw and actions and int(stage_kw.group(1)) == k:
                raise PlanError(f"{head.text!r} must come before the actions of stage {k}",
                                head.loc)
            elif head.text == ":stagenumber":
                raise PlanError("':stagenumber' belongs only at the start of the first stage",
                                head.loc)
            else:
                if stage_kw or action_kw:
                    raise PlanError(f"expected {' or '.join(map(repr, expected))} "
                                    f"(this is stage {k}), found {head.describe()}", head.loc)
                raise _keyword_error(head, expected)
        if "success" not in conditions:
            raise PlanError(f"stage {k} has no ':stage_{k}_success' condition", group.loc)
        if not actions:
            raise PlanError(f"expected '(:action1 ACTION)' in stage {k}, found ')'", group.end)
        true, false = n.BoolConst(True, loc=group.loc), n.BoolConst(False, loc=group.loc)
        stage = n.Stage(k, conditions.get("precondition", true), conditions["success"],
                        conditions.get("failure", false), conditions.get("else", false),
                        tuple(actions), loc=group.loc)
        return stage, count


def parse_plans(text: str, file: str = "<string>") -> list[n.Plan]:
    """Parse every ``(define ...)`` of ``text``; raise PlanError/PlanPoolError if any is bad.

    ``file`` is only used in locations. Duplicate plan names in the text are an error.
    """
    plans: list[n.Plan] = []
    errors: list[PlanError] = []
    for form in read(text, file):
        try:
            plans.append(_PlanBuilder(form).build())
        except PlanError as exc:
            errors.append(exc)
    errors.extend(duplicate_name_errors(plans))
    raise_collected(sorted(errors, key=lambda e: (e.line, e.column)))
    return plans


def duplicate_name_errors(plans: Iterable[n.Plan]) -> list[PlanError]:
    """One error per plan whose name an earlier plan already uses."""
    first: dict[str, SourceLoc] = {}
    errors = []
    for plan in plans:
        if plan.name in first:
            errors.append(PlanError(f"duplicate plan name {plan.name!r} (first defined at "
                                    f"{first[plan.name]})", plan.loc))
        else:
            first[plan.name] = plan.loc
    return errors
