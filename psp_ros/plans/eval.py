"""Evaluation: plans compiled into closures over an :class:`EvalContext`.

Compiling once per (plan, pitch) resolves every name, folds constant numbers, points
and regions, and leaves small closures; checking the preconditions of a 45-plan pool
then costs a few hundred microseconds (see docs/plan-language.md, "Evaluation").

The state must be in our team's frame (``WorldState.mirrored()`` for the right
team): indices 0..10 are our players, 11..21 the opponents, +x attacks. Points that
closures return may be views into the state or shared constants: treat them as
read-only (``ResolvedAction.target`` is a private copy).
"""

from __future__ import annotations

import dataclasses
import math
import operator
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from psp_ros.plans import nodes as n
from psp_ros.plans.shapes import CircleShape, RectShape, Shape, TriShape
from psp_ros.plans.vocabulary import OWNER_SIDES, PLAY_MODES, POINTS, REGIONS
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, WorldState


@dataclass(slots=True)
class EvalContext:
    """What formulas read: the state (our frame), the pitch, the role binding, the stage clock."""

    state: WorldState
    pitch: Pitch
    binding: Mapping[str, int] = field(default_factory=dict)  # role -> player index 0..10
    stage_cycles: int = 0  # cycles since the current stage started


CondFn = Callable[[EvalContext], bool]
NumFn = Callable[[EvalContext], float]
PointFn = Callable[[EvalContext], np.ndarray]
RegionFn = Callable[[EvalContext], Shape]

_NO_ROLES: Mapping[str, int] = MappingProxyType({})
_COMPARE = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}
_TEAMS = {"teammates": (0, N_PER_TEAM), "opponents": (N_PER_TEAM, N_PLAYERS)}


def _frozen(x: float, y: float) -> np.ndarray:
    a = np.array([x, y], dtype=float)
    a.flags.writeable = False
    return a


def _all_of(fs: tuple[CondFn, ...]) -> CondFn:
    """``all(f(c) for f in fs)``, short-circuit, without a generator per evaluation (a
    plan's screen is evaluated for every plan of the pool at every decision point)."""
    def all_of(c: EvalContext) -> bool:
        for f in fs:  # noqa: SIM110 (the generator all() would take is the cost)
            if not f(c):
                return False
        return True
    return all_of


def _any_of(fs: tuple[CondFn, ...]) -> CondFn:
    """``any(f(c) for f in fs)``, short-circuit, without a generator per evaluation."""
    def any_of(c: EvalContext) -> bool:
        for f in fs:  # noqa: SIM110
            if f(c):
                return True
        return False
    return any_of


def _closest_index(pts: np.ndarray, p: np.ndarray) -> int:
    """Row of ``pts`` nearest to ``p`` (lowest row on ties)."""
    px, py = p.tolist()
    return _nearest(pts.tolist(), range(len(pts)), px, py)


def _nearest(pts: Sequence[Sequence[float]], rows: Iterable[int], px: float, py: float
             ) -> int:
    """Of ``rows`` (ascending, at least one), the one whose point in ``pts`` is nearest
    to (px, py); the first on ties.

    Plain floats, not numpy: on the 10 or 11 players of a role map, numpy's per-call
    cost is most of the work. The values are ``np.argmin`` of the squared distances
    as ``np.einsum`` computes them (dx*dx + dy*dy, no fused multiply-add), NaN
    included: the first NaN wins, as in argmin.
    """
    best, best_d = -1, math.inf
    for i in rows:
        x, y = pts[i]
        dx, dy = x - px, y - py
        d = dx * dx + dy * dy
        if d != d:  # NaN: argmin's answer
            return i
        if d < best_d or best < 0:
            best, best_d = i, d
    if best < 0:
        raise ValueError("no points to choose the nearest from")
    return best


def iter_nodes(node: object) -> Iterator[object]:
    """``node`` and every AST node below it (depth first)."""
    yield node
    if dataclasses.is_dataclass(node):
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            for item in value if isinstance(value, tuple) else (value,):
                if dataclasses.is_dataclass(item):
                    yield from iter_nodes(item)


def roles_used(node: object) -> frozenset[str]:
    """Role names a formula reads (positions, ``player_in``, ``ball_owner ROLE``)."""
    used = set()
    for sub in iter_nodes(node):
        if isinstance(sub, n.RolePos | n.PlayerIn):
            used.add(sub.role)
        elif isinstance(sub, n.BallOwner) and sub.owner not in OWNER_SIDES:
            used.add(sub.owner)
    return frozenset(used)


class _Compiler:
    """Turns AST nodes into closures for one pitch."""

    def __init__(self, pitch: Pitch) -> None:
        self.named_points = {name: _frozen(*fn(pitch)) for name, fn in POINTS.items()}
        self.named_regions = {name: RectShape(*fn(pitch)) for name, fn in REGIONS.items()}

    # --- constants ---------------------------------------------------------------------

    def static_number(self, node: n.NumExpr) -> float | None:
        return node.value if isinstance(node, n.Num) else None

    def static_point(self, node: n.Point) -> np.ndarray | None:
        if isinstance(node, n.NamedPoint):
            return self.named_points[node.name]
        if isinstance(node, n.XY):
            x, y = self.static_number(node.x), self.static_number(node.y)
            return None if x is None or y is None else _frozen(x, y)
        if isinstance(node, n.Rel):
            base = self.static_point(node.base)
            dx, dy = self.static_number(node.dx), self.static_number(node.dy)
            if base is None or dx is None or dy is None:
                return None
            return _frozen(base[0] + dx, base[1] + dy)
        return None

    def static_region(self, node: n.Region) -> Shape | None:
        if isinstance(node, n.NamedRegion):
            return self.named_regions[node.name]
        if isinstance(node, n.Rect):
            bounds = [self.static_number(v) for v in (node.x1, node.y1, node.x2, node.y2)]
            return None if None in bounds else RectShape(*bounds)
        if isinstance(node, n.Circle):
            c, r = self.static_point(node.centre), self.static_number(node.radius)
            return None if c is None or r is None else CircleShape(c, r)
        if isinstance(node, n.Tri):
            corners = [self.static_point(p) for p in (node.a, node.b, node.c)]
            if any(p is None for p in corners):
                return None
            return TriShape(*corners)
        return None

    # --- numbers -----------------------------------------------------------------------

    def number(self, node: n.NumExpr) -> NumFn:
        match node:
            case n.Num(value=value):
                return lambda c: value
            case n.Coord(axis=axis, point=point):
                i = 0 if axis == "x" else 1
                pf = self.point(point)
                return lambda c: float(pf(c)[i])
            case n.Dist(a=a, b=b):
                pa, pb = self.point(a), self.point(b)

                def dist(c: EvalContext) -> float:
                    p, q = pa(c), pb(c)
                    return math.hypot(p[0] - q[0], p[1] - q[1])

                return dist
            case n.CountIn(team=team, region=region):
                lo, hi = _TEAMS[team]
                rf = self.region(region)
                return lambda c: float(np.count_nonzero(rf(c).contains_many(c.state.pos[lo:hi])))
            case n.StageCycles():
                return lambda c: float(c.stage_cycles)
        raise TypeError(f"not a number node: {node!r}")

    # --- points ------------------------------------------------------------------------

    def point(self, node: n.Point) -> PointFn:
        const = self.static_point(node)
        if const is not None:
            return lambda c: const
        match node:
            case n.Ball():
                return lambda c: c.state.ball_pos
            case n.RolePos(role=role):
                return lambda c: c.state.pos[c.binding[role]]
            case n.XY(x=x, y=y):
                xf, yf = self.number(x), self.number(y)
                return lambda c: np.array([xf(c), yf(c)])
            case n.Rel(base=base, dx=dx, dy=dy):
                bf = self.point(base)
                sx, sy = self.static_number(dx), self.static_number(dy)
                if sx is not None and sy is not None:
                    offset = _frozen(sx, sy)
                    return lambda c: bf(c) + offset
                dxf, dyf = self.number(dx), self.number(dy)
                return lambda c: bf(c) + np.array([dxf(c), dyf(c)])
            case n.Toward(origin=origin, target=target, distance=distance):
                of, tf, df = self.point(origin), self.point(target), self.number(distance)

                def toward(c: EvalContext) -> np.ndarray:
                    o, t = of(c), tf(c)
                    v = t - o
                    length = math.hypot(v[0], v[1])
                    if length < 1e-9:  # no direction: stay at the origin
                        return np.array(o, dtype=float)
                    return o + v * (df(c) / length)

                return toward
            case n.ClosestOpponent():
                of = self.opponent(node)
                return lambda c: c.state.pos[of(c)]
        raise TypeError(f"not a point node: {node!r}")

    def opponent(self, node: n.ClosestOpponent) -> Callable[[EvalContext], int]:
        """Index (11..21) of the opponent nearest to the node's point."""
        pf = self.point(node.point)
        return lambda c: N_PER_TEAM + _closest_index(c.state.pos[N_PER_TEAM:], pf(c))

    # --- regions -----------------------------------------------------------------------

    def region(self, node: n.Region) -> RegionFn:
        const = self.static_region(node)
        if const is not None:
            return lambda c: const
        match node:
            case n.Rect(x1=x1, y1=y1, x2=x2, y2=y2):
                f1, g1, f2, g2 = (self.number(v) for v in (x1, y1, x2, y2))
                return lambda c: RectShape(f1(c), g1(c), f2(c), g2(c))
            case n.Circle(centre=centre, radius=radius):
                pf, rf = self.point(centre), self.number(radius)
                return lambda c: CircleShape(pf(c), rf(c))
            case n.Tri(a=a, b=b, c=third):
                fa, fb, fc = self.point(a), self.point(b), self.point(third)
                return lambda c: TriShape(fa(c), fb(c), fc(c))
        raise TypeError(f"not a region node: {node!r}")

    # --- conditions --------------------------------------------------------------------

    def condition(self, node: n.Condition) -> CondFn:
        match node:
            case n.BoolConst(value=value):
                return lambda c: value
            case n.And(items=items):
                fs = tuple(self.condition(i) for i in items)
                if len(fs) == 1:
                    return fs[0]
                if len(fs) == 2:
                    a, b = fs
                    return lambda c: a(c) and b(c)
                return _all_of(fs)
            case n.Or(items=items):
                fs = tuple(self.condition(i) for i in items)
                if len(fs) == 1:
                    return fs[0]
                if len(fs) == 2:
                    a, b = fs
                    return lambda c: a(c) or b(c)
                return _any_of(fs)
            case n.Not(item=item):
                f = self.condition(item)
                return lambda c: not f(c)
            case n.BallIn(region=region):
                rf = self.region(region)
                return lambda c: rf(c).contains(c.state.ball_pos)
            case n.PlayerIn(role=role, region=region):
                rf = self.region(region)
                return lambda c: rf(c).contains(c.state.pos[c.binding[role]])
            case n.BallOwner(owner="ours"):
                return lambda c: 0 <= c.state.ball_owner < N_PER_TEAM
            case n.BallOwner(owner="theirs"):
                return lambda c: c.state.ball_owner >= N_PER_TEAM
            case n.BallOwner(owner="none"):
                return lambda c: c.state.ball_owner < 0
            case n.BallOwner(owner=role):
                return lambda c: c.state.ball_owner == c.binding[role]
            case n.Compare(op=op, left=left, right=right):
                fn, lf = _COMPARE[op], self.number(left)
                k = self.static_number(right)
                if k is not None:
                    return lambda c: fn(lf(c), k)
                rf = self.number(right)
                return lambda c: fn(lf(c), rf(c))
            case n.PlayModeIs(modes=modes):
                wanted = frozenset(PLAY_MODES[m] for m in modes)
                return lambda c: c.state.play_mode in wanted
        raise TypeError(f"not a condition node: {node!r}")


# --- compiled plans ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ResolvedAction:
    """An action with its targets evaluated: what a player is asked to do now.

    ``target`` is the ball's destination (pass, dribble, shoot) or the player's
    (move); None for hold, intercept and mark. ``receiver`` (pass to a role) and
    ``opponent`` (mark) are player indices.
    """

    kind: n.ActionKind
    role: str
    player: int
    target: np.ndarray | None = None
    receiver: int | None = None
    opponent: int | None = None


@dataclass(frozen=True, slots=True)
class CompiledAction:
    """An action with its target and opponent selector compiled."""

    action: n.Action
    target: PointFn | None
    opponent: Callable[[EvalContext], int] | None

    def resolve(self, ctx: EvalContext) -> ResolvedAction:
        a = self.action
        target = None if self.target is None else np.array(self.target(ctx), dtype=float)
        return ResolvedAction(
            a.kind, a.role, ctx.binding[a.role], target,
            None if a.receiver is None else ctx.binding[a.receiver],
            None if self.opponent is None else self.opponent(ctx),
        )


@dataclass(frozen=True, slots=True)
class CompiledStage:
    """A stage's four conditions as closures, and its actions to resolve at stage start."""

    stage: n.Stage
    precondition: CondFn
    success: CondFn
    failure: CondFn
    else_: CondFn
    actions: tuple[CompiledAction, ...]

    def resolve(self, ctx: EvalContext) -> tuple[ResolvedAction, ...]:
        """Every action's targets in ``ctx`` (the language fixes them at stage start)."""
        return tuple(a.resolve(ctx) for a in self.actions)


@dataclass(frozen=True, slots=True)
class CompiledRoles:
    """Role mapping: ``(unum N)`` roles are reserved first, then each ``closest_to`` role
    in declaration order takes the nearest field player not mapped yet."""

    names: tuple[str, ...]  # declaration order
    fixed: tuple[tuple[str, int], ...]  # (role, player index)
    nearest: tuple[tuple[str, PointFn | None, RegionFn | None], ...]
    pitch: Pitch

    def map(self, state: WorldState) -> dict[str, int] | None:
        free = [True] * N_PER_TEAM
        free[0] = False  # the goalkeeper plays a role only when named by (unum 1)
        binding: dict[str, int] = {}
        for role, index in self.fixed:
            binding[role] = index
            free[index] = False
        ctx = EvalContext(state, self.pitch, binding)
        ours = None
        for role, point_fn, region_fn in self.nearest:
            candidates = [i for i, f in enumerate(free) if f]
            if not candidates:
                return None
            if point_fn is not None:
                if ours is None:
                    ours = state.pos[:N_PER_TEAM].tolist()
                px, py = point_fn(ctx).tolist()
                best = _nearest(ours, candidates, px, py)
            else:
                pts = state.pos[candidates]
                shape = region_fn(ctx)
                d = pts - shape.centre
                to_centre = np.einsum("ij,ij->i", d, d)
                # Nearest to the region; players inside it (distance 0) by nearness
                # to its centre; then the lowest index (lexsort is stable).
                best = candidates[int(np.lexsort((to_centre, shape.distance_many(pts)))[0])]
            binding[role] = best
            free[best] = False
        return {name: binding[name] for name in self.names}


@dataclass(frozen=True, slots=True)
class CompiledPlan:
    """A plan ready to run on one pitch. See :meth:`activate` for the decision point."""

    plan: n.Plan
    pitch: Pitch
    precondition: CondFn  # the whole precondition (needs the binding if it uses roles)
    screen: CondFn  # its conjuncts that use no role: checked before mapping the roles
    bound: CondFn | None  # its conjuncts that use roles (None: there are none)
    roles: CompiledRoles
    stages: tuple[CompiledStage, ...]

    @property
    def name(self) -> str:
        return self.plan.name

    def map_roles(self, state: WorldState) -> dict[str, int] | None:
        return self.roles.map(state)

    def context(self, state: WorldState, binding: Mapping[str, int],
                stage_cycles: int = 0) -> EvalContext:
        return EvalContext(state, self.pitch, binding, stage_cycles)

    def activate(self, state: WorldState, unbound: EvalContext | None = None
                 ) -> dict[str, int] | None:
        """The role binding if the plan is active in ``state`` (precondition holds), else None.

        The precondition may mention roles, so those conjuncts are evaluated under the
        binding; the others are checked first, so the mapping is skipped when they fail.
        ``unbound``: a context of ``state`` on this pitch without roles (``no_roles``),
        which a caller checking a whole pool makes once for all its plans.
        """
        if unbound is None:
            unbound = no_roles(state, self.pitch)
        if not self.screen(unbound):
            return None
        binding = self.roles.map(state)
        if binding is None:
            return None
        if self.bound is not None and not self.bound(EvalContext(state, self.pitch, binding)):
            return None
        return binding


def no_roles(state: WorldState, pitch: Pitch) -> EvalContext:
    """The context conditions without roles are evaluated in (read-only: formulas only
    read their context, so one serves every plan of a pool)."""
    return EvalContext(state, pitch, _NO_ROLES)


def compile_plan(plan: n.Plan, pitch: Pitch) -> CompiledPlan:
    comp = _Compiler(pitch)
    fixed, nearest = [], []
    for r in plan.roles:
        if isinstance(r.formula, n.Unum):
            fixed.append((r.name, r.formula.number - 1))
        elif isinstance(r.formula.target, n.NamedRegion | n.Rect | n.Tri | n.Circle):
            nearest.append((r.name, None, comp.region(r.formula.target)))
        else:
            nearest.append((r.name, comp.point(r.formula.target), None))
    roles = CompiledRoles(plan.role_names, tuple(fixed), tuple(nearest), pitch)
    stages = tuple(
        CompiledStage(
            s, comp.condition(s.precondition), comp.condition(s.success),
            comp.condition(s.failure), comp.condition(s.else_),
            tuple(
                CompiledAction(
                    a, None if a.target is None else comp.point(a.target),
                    None if a.opponent is None else comp.opponent(a.opponent),
                )
                for a in s.actions
            ),
        )
        for s in plan.stages
    )
    pre = plan.precondition
    conjuncts = pre.items if isinstance(pre, n.And) else (pre,)
    free = tuple(c for c in conjuncts if not roles_used(c))
    tied = tuple(c for c in conjuncts if roles_used(c))
    screen = comp.condition(n.And(free)) if free else comp.condition(n.BoolConst(True))
    bound = comp.condition(n.And(tied)) if tied else None
    return CompiledPlan(plan, pitch, comp.condition(pre), screen, bound, roles, stages)


def compile_condition(node: n.Condition, pitch: Pitch) -> CondFn:
    return _Compiler(pitch).condition(node)


def compile_number(node: n.NumExpr, pitch: Pitch) -> NumFn:
    return _Compiler(pitch).number(node)


def compile_point(node: n.Point, pitch: Pitch) -> PointFn:
    return _Compiler(pitch).point(node)


def compile_region(node: n.Region, pitch: Pitch) -> RegionFn:
    """A function of the context returning the region's shape (``contains``,
    ``contains_many``, ``distance_many``, ``centre``)."""
    return _Compiler(pitch).region(node)


def map_roles(plan: n.Plan, state: WorldState, pitch: Pitch) -> dict[str, int] | None:
    """Role -> player index (0..10) in ``state``; None if not enough field players.

    Compiles the plan on every call: on a hot path keep a :class:`CompiledPlan`.
    """
    return compile_plan(plan, pitch).map_roles(state)


def active_bindings(plans: Sequence[CompiledPlan], state: WorldState
                    ) -> list[tuple[int, dict[str, int]]]:
    """(index, role binding) of the plans whose precondition holds in ``state`` (our
    frame); the role-free conditions of all of them read one context per pitch."""
    out, unbound = [], None
    for i, plan in enumerate(plans):
        if unbound is None or unbound.pitch is not plan.pitch:
            unbound = no_roles(state, plan.pitch)
        binding = plan.activate(state, unbound)
        if binding is not None:
            out.append((i, binding))
    return out


def active_plans(plans: Sequence[CompiledPlan], state: WorldState) -> list[int]:
    """Indices of the plans whose precondition holds in ``state`` (our frame)."""
    return [i for i, _ in active_bindings(plans, state)]
