"""The two plan pools of the paper: config/plans/pool30 (30 plans) and pool45 (pool30's
30 plans, in the same order, plus its own 15; its pool.yaml includes pool30). Checks
their shape (sizes, order, names, that no stage can get stuck), that the mirrored
left/right plans really mirror, that the features cover both wings and the goal, and
that several plans, wing and centre, are active in typical midfield possession against
both opponents."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from plan_states import build_state, midfield_state

from psp_ros.plans import active_plans, compile_plan, features_of, format_plan, load_pool
from psp_ros.plans import nodes as n
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, PlayMode, WorldState
from psp_ros.teams.opponents import OppA, OppB

PITCH = Pitch()
PLANS = Path(__file__).resolve().parents[2] / "config" / "plans"
POOL30, POOL45 = load_pool(PLANS / "pool30"), load_pool(PLANS / "pool45")
POOLS = {"pool30": POOL30, "pool45": POOL45}
COMPILED = {k: [compile_plan(p, PITCH) for p in pool] for k, pool in POOLS.items()}
OPPONENTS = {"opp_a": OppA.style, "opp_b": OppB.style}
OUR_SET_PIECES = {"our_kick_in", "our_corner_kick", "our_goal_kick", "our_kick_off"}
# Typical moments of possession in midfield: ball positions (our frame).
MIDFIELD = [(0.0, 0.0), (10.0, 15.0), (10.0, -15.0), (-10.0, 0.0)]


# --- helpers ---------------------------------------------------------------------------


def nodes_in(node: object) -> Iterator[object]:
    """``node`` and every AST node below it."""
    yield node
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        for f in dataclasses.fields(node):
            value = getattr(node, f.name)
            for item in value if isinstance(value, tuple) else (value,):
                if dataclasses.is_dataclass(item):
                    yield from nodes_in(item)


def kind(plan: n.Plan) -> str:
    """'wing' or 'centre' from the plan's file (left_wing.plan, extra_centre.plan...)."""
    stem = Path(plan.loc.file).stem
    return "wing" if stem.endswith("wing") else "centre" if stem.endswith("centre") else stem


def mirrored_y(state: WorldState) -> WorldState:
    """The same situation reflected in the x axis (left and right touchlines swapped)."""
    m = state.copy()
    m.pos[:, 1] *= -1.0
    m.ball_pos[1] *= -1.0
    return m


def partner(name: str) -> str:
    return name.replace("left", "\0").replace("right", "left").replace("\0", "right")


# --- shape -----------------------------------------------------------------------------


def test_pool_sizes_and_unique_names() -> None:
    assert len(POOL30) == 30
    assert len(POOL45) == 45
    for pool in POOLS.values():
        assert len(set(pool.names)) == len(pool.names)


def test_pool45_starts_with_pool30_in_order() -> None:
    assert list(POOL45.plans[:30]) == list(POOL30.plans)        # equal ignoring locations
    assert [format_plan(p) for p in POOL45.plans[:30]] == [format_plan(p) for p in POOL30]
    assert not set(POOL45.names[30:]) & set(POOL30.names)
    # pool30's plans are read from pool30's own files (pool45 includes them, no copies).
    assert POOL45.files[:len(POOL30.files)] == POOL30.files
    assert {Path(f).parent.name for f in POOL45.files[len(POOL30.files):]} == {"pool45"}


@pytest.mark.parametrize("pool", POOLS)
def test_every_stage_can_end(pool: str) -> None:
    """A failure and a time-out else in every stage, so that no plan gets stuck."""
    never = n.BoolConst(False)
    for plan in POOLS[pool]:
        for stage in plan.stages:
            where = f"{plan.name} stage {stage.index}"
            assert stage.failure != never, where
            assert stage.else_ != never, where
            assert any(isinstance(x, n.StageCycles) for x in nodes_in(stage.else_)), where
            assert any(isinstance(x, n.BallOwner) and x.owner == "theirs"
                       for x in nodes_in(stage.failure)), where


@pytest.mark.parametrize("pool", POOLS)
def test_preconditions_need_our_ball_or_our_set_piece(pool: str) -> None:
    for plan in POOLS[pool]:
        pre = list(nodes_in(plan.precondition))
        modes = {m for x in pre if isinstance(x, n.PlayModeIs) for m in x.modes}
        ours = any(isinstance(x, n.BallOwner) and x.owner not in ("theirs", "none")
                   for x in pre)
        assert (ours and modes == {"play_on"}) or (modes and modes <= OUR_SET_PIECES), plan.name


@pytest.mark.parametrize("pool", POOLS)
def test_most_plans_end_with_a_shot(pool: str) -> None:
    last = [p.stages[-1].actions for p in POOLS[pool]]
    shots = sum(any(a.kind is n.ActionKind.SHOOT for a in acts) for acts in last)
    assert shots >= 0.9 * len(last)


@pytest.mark.parametrize("pool", POOLS)
def test_every_plan_has_a_comment(pool: str) -> None:
    for file in POOLS[pool].files:
        lines = Path(file).read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines):
            if line.startswith("(define"):
                assert lines[i - 1].startswith(";;"), f"{file}:{i + 1}"


# --- both wings --------------------------------------------------------------------------


def test_mirrored_pairs_mirror() -> None:
    """left_X and right_X (and left_to_right / right_to_left) are exact mirror images:
    active in mirrored situations with the same players, features f1 and f2 swapped."""
    by_name = dict(zip(POOL45.names, COMPILED["pool45"], strict=True))
    pairs = sorted({tuple(sorted((a, partner(a)))) for a in by_name if partner(a) != a})
    assert all(b in by_name for _, b in pairs)
    assert len(pairs) >= 12
    rng = np.random.default_rng(7)
    hits = 0
    for k in range(120):
        ball = (rng.uniform(-45, 48), rng.uniform(-33, 33))
        state = midfield_state(ball, OPPONENTS["opp_a" if k % 2 else "opp_b"])
        state.pos[1:] += rng.normal(0.0, 4.0, state.pos[1:].shape)
        state.pos[state.ball_owner] = state.ball_pos
        mirror = mirrored_y(state)
        for a, b in pairs:
            binding = by_name[a].activate(state)
            assert binding == by_name[b].activate(mirror), (a, ball)
            hits += binding is not None
            np.testing.assert_allclose(features_of(by_name[a], state),
                                       features_of(by_name[b], mirror)[[1, 0, 2]],
                                       atol=1e-9, err_msg=f"{a} at {ball}")
    assert hits >= 100


@pytest.mark.parametrize("pool", POOLS)
def test_features_cover_both_wings_and_the_goal(pool: str) -> None:
    state = midfield_state((0.0, 0.0), OPPONENTS["opp_a"])
    plans = POOLS[pool].plans
    f = np.array([features_of(c, state) for c in COMPILED[pool]])
    left = f[:, 0] > f[:, 1] + 0.03
    right = f[:, 1] > f[:, 0] + 0.03
    goalward = f[:, 2] > f[:, :2].max(axis=1)
    assert left.sum() >= 2 and right.sum() >= 2 and goalward.sum() >= 5
    # Wing plans move the ball across the pitch far more than the centre plans do.
    lateral = f[:, 0] + f[:, 1]
    wing = np.array([kind(p) == "wing" for p in plans])
    centre = np.array([kind(p) == "centre" for p in plans])
    assert wing.sum() >= 10 and centre.sum() >= 6
    assert lateral[wing].mean() > 2 * lateral[centre].mean()
    assert (f[:, 2] > 0).mean() > 0.9                  # nearly every plan gains ground


# --- activity ----------------------------------------------------------------------------


@pytest.mark.parametrize("opponents", OPPONENTS)
@pytest.mark.parametrize("ball", MIDFIELD)
@pytest.mark.parametrize("pool", POOLS)
def test_several_plans_active_in_midfield(pool: str, ball: tuple[float, float],
                                          opponents: str) -> None:
    state = midfield_state(ball, OPPONENTS[opponents])
    active = active_plans(COMPILED[pool], state)
    assert len(active) >= 3, [POOLS[pool].names[i] for i in active]
    if pool == "pool30":
        assert len(active) <= 8, [POOLS[pool].names[i] for i in active]
    kinds = {kind(POOLS[pool].plans[i]) for i in active}
    assert len(kinds) >= 2, kinds                                  # a real choice
    if ball == (0.0, 0.0):
        assert {"wing", "centre"} <= kinds


@pytest.mark.parametrize(("mode", "ball", "modes"), [
    (PlayMode.KICK_IN_LEFT, (10.0, 34.0), "our_kick_in"),
    (PlayMode.KICK_IN_LEFT, (-20.0, -34.0), "our_kick_in"),
    (PlayMode.CORNER_KICK_LEFT, (51.5, 33.0), "our_corner_kick"),
    (PlayMode.CORNER_KICK_LEFT, (51.5, -33.0), "our_corner_kick"),
    (PlayMode.GOAL_KICK_LEFT, (-47.0, 9.16), "our_goal_kick"),
    (PlayMode.KICK_OFF_LEFT, (0.0, 0.0), "our_kick_off"),
])
def test_set_piece_plans(mode: PlayMode, ball: tuple[float, float], modes: str) -> None:
    """Only the plans of that set piece are active, and their first stage does not fail
    at once although an opponent touched the ball last (that is why it went out)."""
    base = midfield_state((0.0, 0.0), OPPONENTS["opp_a"])
    state = build_state(dict(enumerate(map(tuple, base.pos))), ball, N_PER_TEAM + 5, mode)
    for pool, compiled in COMPILED.items():
        active = active_plans(compiled, state)
        assert active, pool
        for i in active:
            plan = POOLS[pool].plans[i]
            assert any(isinstance(x, n.PlayModeIs) and modes in x.modes
                       for x in nodes_in(plan.precondition)), plan.name
            ctx = compiled[i].context(state, compiled[i].activate(state), stage_cycles=0)
            first = compiled[i].stages[0]
            assert not first.failure(ctx) and not first.success(ctx), plan.name
            resolved = first.resolve(ctx)
            assert len(resolved) == len(plan.stages[0].actions)
            for action in resolved:
                if action.target is not None:
                    assert np.all(np.abs(action.target) <= [PITCH.length / 2, PITCH.width / 2])


def test_state_helper_sanity() -> None:
    state = midfield_state((10.0, 15.0), OPPONENTS["opp_a"])
    assert state.pos.shape == (N_PLAYERS, 2)
    assert np.allclose(state.pos[state.ball_owner], (10.0, 15.0))
    assert state.ball_owner < N_PER_TEAM
    assert re.fullmatch(r"sha256:[0-9a-f]{16}", POOL30.identity)
    assert POOL45.identity != POOL30.identity
