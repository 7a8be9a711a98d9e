"""Plans back to text: canonical plan source (parses to an equal plan) and a readable
summary for ``psp-ros plans show``. The canonical text also defines a pool's identity
hash, so comments and layout never change it."""

from __future__ import annotations

from psp_ros.plans import nodes as n


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() and abs(value) < 1e15 else repr(value)


def format_expr(node: object) -> str:
    """One formula (condition, number, point, region, role mapping or action) as text."""
    f = format_expr
    match node:
        case n.Num(value=v):
            return _num(v)
        case n.Coord(axis=axis, point=n.Ball()):
            return f"(ball_{axis})"
        case n.Coord(axis=axis, point=p):
            return f"({axis} {f(p)})"
        case n.Dist(a=a, b=b):
            return f"(dist {f(a)} {f(b)})"
        case n.CountIn(team=team, region=r):
            return f"({team}_in {f(r)})"
        case n.StageCycles():
            return "(stage_cycles)"
        case n.Ball():
            return "ball"
        case n.NamedPoint(name=name) | n.NamedRegion(name=name):
            return name
        case n.RolePos(role=role):
            return role
        case n.XY(x=x, y=y):
            return f"(point {f(x)} {f(y)})"
        case n.Rel(base=b, dx=dx, dy=dy):
            return f"(rel {f(b)} {f(dx)} {f(dy)})"
        case n.Toward(origin=o, target=t, distance=d):
            return f"(toward {f(o)} {f(t)} {f(d)})"
        case n.ClosestOpponent(point=p):
            return f"(closest_opponent_to {f(p)})"
        case n.Rect(x1=x1, y1=y1, x2=x2, y2=y2):
            return f"(rect {f(x1)} {f(y1)} {f(x2)} {f(y2)})"
        case n.Tri(a=a, b=b, c=c):
            return f"(tri {f(a)} {f(b)} {f(c)})"
        case n.Circle(centre=c, radius=r):
            return f"(circle {f(c)} {f(r)})"
        case n.BoolConst(value=v):
            return "true" if v else "false"
        case n.And(items=items):
            return "(and " + " ".join(map(f, items)) + ")"
        case n.Or(items=items):
            return "(or " + " ".join(map(f, items)) + ")"
        case n.Not(item=item):
            return f"(not {f(item)})"
        case n.BallIn(region=r):
            return f"(ball_in {f(r)})"
        case n.BallOwner(owner=owner):
            return f"(ball_owner {owner})"
        case n.PlayerIn(role=role, region=r):
            return f"(player_in {role} {f(r)})"
        case n.Compare(op=op, left=a, right=b):
            return f"({op} {f(a)} {f(b)})"
        case n.PlayModeIs(modes=modes):
            return "(play_mode " + " ".join(modes) + ")"
        case n.ClosestTo(target=t):
            return f"(closest_to {f(t)})"
        case n.Unum(number=k):
            return f"(unum {k})"
        case n.Action(kind=kind, role=role, receiver=str() as receiver):
            return f"({kind.value} {role} {receiver})"
        case n.Action(kind=kind, role=role, opponent=n.ClosestOpponent() as opp):
            return f"({kind.value} {role} {f(opp)})"
        case n.Action(kind=kind, role=role, target=None):
            return f"({kind.value} {role})"
        case n.Action(kind=kind, role=role, target=t):
            return f"({kind.value} {role} {f(t)})"
    raise TypeError(f"not a plan formula: {node!r}")


def format_plan(plan: n.Plan) -> str:
    """Canonical source text of ``plan`` (every stage clause written out)."""
    lines = [f"(define ({plan.name})", f"  (:plan_precondition {format_expr(plan.precondition)})",
             f"  ((:agentnumber {len(plan.roles)})"]
    lines += [f"   (role {r.name} {format_expr(r.formula)})" for r in plan.roles]
    lines[-1] += ")"
    for s in plan.stages:
        k = s.index
        head = f"  ((:stagenumber {len(plan.stages)})\n   " if k == 1 else "  ("
        lines.append(f"{head}(:stage_{k}_precondition {format_expr(s.precondition)})")
        lines.append(f"   (:stage_{k}_success {format_expr(s.success)})")
        lines.append(f"   (:stage_{k}_failure {format_expr(s.failure)})")
        lines.append(f"   (:stage_{k}_else {format_expr(s.else_)})")
        lines += [f"   (:action{i} {format_expr(a)})" for i, a in enumerate(s.actions, 1)]
        lines[-1] += ")"
    if plan.effect is not None:
        lines.append(f"  (:effect {format_expr(plan.effect)})")
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def describe_plan(plan: n.Plan) -> str:
    """A readable summary: name, precondition, roles with mapping, stages, effect."""
    width = max(len(r.name) for r in plan.roles) if plan.roles else 0
    out = [f"plan {plan.name}  ({plan.loc})",
           f"  precondition: {format_expr(plan.precondition)}",
           f"  roles ({len(plan.roles)}):"]
    out += [f"    {r.name:<{width}}  <- {format_expr(r.formula)}" for r in plan.roles]
    out.append(f"  stages ({len(plan.stages)}):")
    for s in plan.stages:
        out.append(f"    stage {s.index}")
        out.append(f"      precondition: {format_expr(s.precondition)}")
        out.append(f"      success:      {format_expr(s.success)}")
        out.append(f"      failure:      {format_expr(s.failure)}")
        out.append(f"      else:         {format_expr(s.else_)}")
        out += [f"      action {i}:     {format_expr(a)}" for i, a in enumerate(s.actions, 1)]
    if plan.effect is not None:
        out.append(f"  effect: {format_expr(plan.effect)}")
    return "\n".join(out)
