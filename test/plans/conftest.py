"""Fixtures of the plan-language tests."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from plan_states import build_state

from psp_ros.sim.state import WorldState


@pytest.fixture
def make_state() -> Callable[..., WorldState]:
    """``build_state(players, ball, owner, mode)``: see plan_states.py."""
    return build_state
