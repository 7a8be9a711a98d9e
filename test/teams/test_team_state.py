"""A team's checkpoint (save_state / load_state), and the referee's pickle: a copy built
the same way and loaded from one plays on exactly as the original."""

from __future__ import annotations

import pickle

import pytest

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_away_team, make_home_team
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import state_digest

CFG = load_sim_config(None)


@pytest.mark.parametrize(("home", "away"), [("psp", "opp_a"), ("non-planning", "opp_b")])
def test_a_team_loaded_from_its_state_plays_on_as_the_original(home, away):
    whole = Match(home, away, CFG, 3)
    whole.run(600)
    resumed = Match(home, away, CFG, 3)
    resumed.run(250)
    # Fresh copies (as a restarted node builds them), loaded from the saved state.
    new_home, new_away = make_home_team(home, CFG, 3), make_away_team(away, CFG, 3)
    new_home.load_state(resumed.home.save_state())
    new_away.load_state(resumed.away.save_state())
    resumed.home, resumed.away = new_home, new_away
    resumed.run(350)
    assert resumed.state.cycle == whole.state.cycle == 600
    assert state_digest(resumed.state) == state_digest(whole.state)
    if home == "psp":
        assert resumed.home.status() == whole.home.status()


def test_the_psp_state_leaves_the_plan_pool_out():
    team = make_home_team("psp", CFG, 1)
    data = team.save_state()
    assert len(data) < len(pickle.dumps(team)) / 10  # the pool is ~120 KB of it
    assert "pool" not in pickle.loads(data)


def test_a_pickled_referee_steps_on_as_the_original():
    whole = Match("psp", "opp_a", CFG, 5)
    whole.run(500)
    part = Match("psp", "opp_a", CFG, 5)
    part.run(200)
    part.referee = pickle.loads(pickle.dumps(part.referee))
    part.run(300)
    assert state_digest(part.state) == state_digest(whole.state)
