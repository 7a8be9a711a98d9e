"""The typed AST of the plan language (frozen, hashable dataclasses).

Every node carries its source location in ``loc``; locations are excluded from
equality and hashing, so two plans parsed from differently formatted text compare
equal when they mean the same. Nodes are pure data: ``eval.py`` compiles them into
closures over a :class:`~psp_ros.sim.geometry.Pitch`, ``printer.py`` prints them back
as canonical plan text. docs/plan-language.md describes every construct.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from psp_ros.plans.errors import NOWHERE, SourceLoc

# --- numbers -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Num:
    value: float
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Coord:
    """``(x POINT)`` / ``(y POINT)``; ``(ball_x)`` and ``(ball_y)`` read as these."""

    axis: str  # "x" or "y"
    point: Point
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Dist:
    a: Point
    b: Point
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class CountIn:
    """``(opponents_in REGION)`` / ``(teammates_in REGION)``: players inside, as a number."""

    team: str  # "opponents" or "teammates"
    region: Region
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class StageCycles:
    """Cycles since the current stage started (stage conditions only)."""

    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


# --- points --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Ball:
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class NamedPoint:
    """A fixed pitch point such as ``opp_goal`` (see vocabulary.POINTS)."""

    name: str
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class RolePos:
    """The current position of the player mapped to ``role``."""

    role: str
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class XY:
    """``(point X Y)``."""

    x: NumExpr
    y: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Rel:
    """``(rel POINT DX DY)``: ``POINT`` shifted by (DX, DY) metres."""

    base: Point
    dx: NumExpr
    dy: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Toward:
    """``(toward FROM TO D)``: the point D metres from FROM in the direction of TO."""

    origin: Point
    target: Point
    distance: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class ClosestOpponent:
    """``(closest_opponent_to POINT)``: an opponent; as a point, that opponent's position."""

    point: Point
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


# --- regions -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class NamedRegion:
    name: str
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Rect:
    """``(rect X1 Y1 X2 Y2)``: axis-aligned, corners in any order, boundary included."""

    x1: NumExpr
    y1: NumExpr
    x2: NumExpr
    y2: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Tri:
    a: Point
    b: Point
    c: Point
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Circle:
    centre: Point
    radius: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


# --- conditions ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class BoolConst:
    value: bool
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class And:
    items: tuple[Condition, ...]
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Or:
    items: tuple[Condition, ...]
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Not:
    item: Condition
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class BallIn:
    region: Region
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class BallOwner:
    """``(ball_owner ours|theirs|none|ROLE)``: who touched the ball last."""

    owner: str
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class PlayerIn:
    role: str
    region: Region
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Compare:
    op: str  # "<", "<=", ">", ">="
    left: NumExpr
    right: NumExpr
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class PlayModeIs:
    """``(play_mode NAME...)``: the play mode is one of the names (our-frame names)."""

    modes: tuple[str, ...]
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


# --- roles, actions, stages, plans ---------------------------------------------------


@dataclass(frozen=True, slots=True)
class ClosestTo:
    """``(closest_to POINT_OR_REGION)``: the free field player nearest to it."""

    target: Point | Region
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Unum:
    """``(unum N)``: our player with uniform number N (the goalkeeper is unum 1)."""

    number: int
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class RoleMapping:
    """``(role NAME FORMULA)``."""

    name: str
    formula: ClosestTo | Unum
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


class ActionKind(enum.Enum):
    PASS = "pass"
    DRIBBLE = "dribble"
    SHOOT = "shoot"
    MOVE = "move"
    HOLD = "hold"
    INTERCEPT = "intercept"
    MARK = "mark"

    @property
    def moves_ball(self) -> bool:
        return self in BALL_ACTIONS


#: The actions that play the ball (one per stage at most).
BALL_ACTIONS = frozenset({ActionKind.PASS, ActionKind.DRIBBLE, ActionKind.SHOOT})


@dataclass(frozen=True, slots=True)
class Action:
    """One role's action in a stage.

    ``target`` is the point the ball (pass, dribble, shoot) or the player (move) goes
    to; for a pass to a role it is ``RolePos(receiver)``. ``opponent`` is set for mark.
    """

    kind: ActionKind
    role: str
    target: Point | None = None
    receiver: str | None = None
    opponent: ClosestOpponent | None = None
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Stage:
    """Stage ``index`` (1-based): its four conditions and its actions (run together)."""

    index: int
    precondition: Condition
    success: Condition
    failure: Condition
    else_: Condition
    actions: tuple[Action, ...]
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)


@dataclass(frozen=True, slots=True)
class Plan:
    name: str
    precondition: Condition
    roles: tuple[RoleMapping, ...]
    stages: tuple[Stage, ...]
    effect: Condition | None = None
    loc: SourceLoc = field(default=NOWHERE, compare=False, repr=False, kw_only=True)

    @property
    def role_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.roles)


NumExpr = Num | Coord | Dist | CountIn | StageCycles
Point = Ball | NamedPoint | RolePos | XY | Rel | Toward | ClosestOpponent
Region = NamedRegion | Rect | Tri | Circle
Condition = BoolConst | And | Or | Not | BallIn | BallOwner | PlayerIn | Compare | PlayModeIs
