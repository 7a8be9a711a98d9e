"""Where the opponents press: what makes OppA a defence of the sides and OppB one of the
centre (docs/experiments.md, "Teams"). Checked on hand-built states, both teams in formation around
our ball carrier, by whether the opponent sends its player first at the ball."""

from __future__ import annotations

import numpy as np
import pytest
from plans.plan_states import midfield_state

from psp_ros.sim.config import load_sim_config
from psp_ros.skills import TeamView
from psp_ros.teams.non_planning import SkillTeam
from psp_ros.teams.opponents import OppA, OppB

CFG = load_sim_config()


def chaser(team: SkillTeam, ball: tuple[float, float]) -> tuple[int, bool]:
    """(the reach in cycles of their field player first at our carrier's ball, whether he
    is sent for it), both teams in formation around the ball."""
    view = TeamView.build(midfield_state(ball, team.style).mirrored(), CFG)
    orders = team.individual_orders(view)
    i = view.fastest(np.arange(1, 11))
    sent = bool(orders.moving[i]) and np.allclose(orders.targets[i], view.intercept_point(i))
    return int(view.reach_cycles[i]), sent


@pytest.mark.parametrize("y", [12.0, -12.0])
def test_opp_b_presses_across_the_width_of_its_block(y: float) -> None:
    # Our carrier 12 m off the axis, in front of their block: inside the block's width
    # (9 m plus its shift with the ball), so it is "the centre" and they go for him
    # although it would take more cycles than their wing press allows.
    team = OppB(CFG, np.random.default_rng(0))
    reach, sent = chaser(team, (15.0, y))
    assert team.style.press_cycles < reach <= team.style.press_cycles_centre
    assert sent


@pytest.mark.parametrize("y", [24.0, -24.0])
def test_opp_b_lets_the_wings_be(y: float) -> None:
    team = OppB(CFG, np.random.default_rng(0))
    reach, sent = chaser(team, (15.0, y))
    assert reach > team.style.press_cycles
    assert not sent


@pytest.mark.parametrize("y", [24.0, -24.0])
def test_opp_a_presses_the_wings(y: float) -> None:
    team = OppA(CFG, np.random.default_rng(0))
    reach, sent = chaser(team, (15.0, y))
    assert reach <= team.style.press_cycles
    assert sent


@pytest.mark.parametrize("y", [5.0, -5.0])
def test_opp_a_is_slack_in_the_centre(y: float) -> None:
    # Their nearest player would get there well within their wing press range, but the
    # ball is in the centre channel, where they step out only briefly.
    team = OppA(CFG, np.random.default_rng(0))
    reach, sent = chaser(team, (15.0, y))
    assert team.style.press_cycles_centre < reach <= team.style.press_cycles
    assert not sent
