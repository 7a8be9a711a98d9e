"""Property tests: whatever the text, loading raises PlanError or succeeds, and a plan
that loads also compiles, evaluates and yields finite features."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from psp_ros.plans import PlanError, compile_plan, features_of, format_plan, parse_plans
from psp_ros.plans.loader import load_plan_file
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import PlayMode, WorldState

EXAMPLES = Path(__file__).resolve().parents[2] / "config" / "plans" / "examples"
VALID = "\n".join(p.read_text() for p in sorted(EXAMPLES.glob("*.plan")))
TOKENS = re.findall(r"\(|\)|[^\s()]+", re.sub(r";[^\n]*", "", VALID))
VOCAB = [*sorted(set(TOKENS)), "-1", "1e400", "0.5", ":x", "#", "((", "))", ";", "\n"]


def _split_plans(tokens: list[str]) -> list[list[str]]:
    """The token lists of the top-level (define ...) forms."""
    plans, current, depth = [], [], 0
    for tok in tokens:
        current.append(tok)
        depth += {"(": 1, ")": -1}.get(tok, 0)
        if depth == 0:
            plans.append(current)
            current = []
    return plans


PLAN_TOKENS = _split_plans(TOKENS)
PITCH = Pitch()
SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _state() -> WorldState:
    rng = np.random.default_rng(7)
    pos = rng.uniform([-52.5, -34], [52.5, 34], (22, 2))
    return WorldState(0, PlayMode.PLAY_ON, (0, 0), pos[4].copy(), np.zeros(2), pos,
                      np.zeros((22, 2)), np.zeros(22), ball_owner=4)


STATE = _state()


def _load_or_plan_error(text: str) -> None:
    try:
        plans = parse_plans(text, "fuzz.plan")
    except PlanError as exc:
        for err in exc.errors:
            assert err.file == "fuzz.plan"
            assert err.line >= 1 and err.column >= 1
            assert err.message
        return
    for plan in plans:
        assert parse_plans(format_plan(plan)) == [plan]
        compiled = compile_plan(plan, PITCH)
        compiled.activate(STATE)
        binding = compiled.map_roles(STATE)
        assert binding is not None
        for stage in compiled.stages:
            ctx = compiled.context(STATE, binding, stage_cycles=10)
            for check in (stage.precondition, stage.success, stage.failure, stage.else_):
                assert isinstance(check(ctx), bool)
            stage.resolve(ctx)
        assert np.all(np.isfinite(features_of(compiled, STATE)))


@SETTINGS
@given(st.text(max_size=300))
def test_random_text_loads_or_raises_plan_error(text: str) -> None:
    _load_or_plan_error(text)


@SETTINGS
@given(st.lists(st.sampled_from(VOCAB), max_size=80))
def test_random_token_soup_loads_or_raises_plan_error(tokens: list[str]) -> None:
    _load_or_plan_error(" ".join(tokens))


@st.composite
def mutated_plan_text(draw: st.DrawFn) -> str:
    """One example plan with a few tokens deleted, duplicated, swapped or replaced,
    or cut short (about 6% of single mutations still give a valid plan)."""
    tokens = list(draw(st.sampled_from(PLAN_TOKENS)))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "replace", "truncate"]))
        i = draw(st.integers(0, len(tokens) - 1))
        if op == "delete":
            del tokens[i]
        elif op == "duplicate":
            tokens.insert(i, tokens[i])
        elif op == "swap":
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif op == "replace":
            tokens[i] = draw(st.sampled_from(VOCAB))
        else:
            tokens = tokens[:i]
        if not tokens:
            break
    return " ".join(tokens)


@SETTINGS
@given(mutated_plan_text())
def test_mutated_plans_load_or_raise_plan_error(text: str) -> None:
    _load_or_plan_error(text)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_in_a_file_load_or_raise_plan_error(tmp_path_factory, data: bytes) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "fuzz.plan"
    path.write_bytes(data)
    try:
        load_plan_file(path)
    except PlanError as exc:
        assert all(e.file == str(path) for e in exc.errors)
