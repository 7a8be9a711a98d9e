"""Every registered team must command all 11 players validly from any legal state."""

import numpy as np
import pytest

from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, Commands, PlayMode, WorldState
from psp_ros.teams import make_team, team_names


def _random_state(rng: np.random.Generator, cycle: int) -> WorldState:
    hl, hw = 52.5, 34.0
    return WorldState(
        cycle=cycle, play_mode=PlayMode(int(rng.integers(0, len(PlayMode)))),
        score=(int(rng.integers(0, 5)), int(rng.integers(0, 5))),
        ball_pos=rng.uniform([-hl - 2, -hw - 2], [hl + 2, hw + 2]),
        ball_vel=rng.uniform(-3, 3, 2) * rng.integers(0, 2),
        pos=rng.uniform([-hl - 3, -hw - 3], [hl + 3, hw + 3], (N_PLAYERS, 2)),
        vel=rng.uniform(-1, 1, (N_PLAYERS, 2)), heading=rng.uniform(-np.pi, np.pi, N_PLAYERS),
        ball_owner=int(rng.integers(-1, N_PLAYERS)), mode_cycle=0,
    )


def test_the_registry_has_the_baseline_and_both_opponents():
    assert {"non-planning", "opp_a", "opp_b"} <= set(team_names())


def test_unknown_team_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"unknown team 'opp_c'.*valid teams: .*opp_a"):
        make_team("opp_c", load_sim_config(), np.random.default_rng(0))


@pytest.mark.parametrize("name", team_names())
def test_team_conformance(name):
    cfg = load_sim_config()
    team = make_team(name, cfg, np.random.default_rng(1))
    rng = np.random.default_rng(2)
    p = cfg.physics
    for cycle in range(2000):
        state = _random_state(rng, cycle)
        if cycle % 3 == 0:  # the ball at a player's feet: the ball-handling branches
            state.ball_pos = state.pos[int(rng.integers(0, N_PER_TEAM))] + rng.uniform(-0.8, 0.8,
                                                                                      2)
        cmd = team.act(state)
        assert isinstance(cmd, Commands) and len(cmd) == N_PER_TEAM
        assert ((cmd.kind >= 0) & (cmd.kind <= 3)).all()
        assert np.isfinite(cmd.power).all() and np.isfinite(cmd.direction).all()
        assert (cmd.power >= p.min_power).all() and (cmd.power <= p.max_power).all()
        assert (np.abs(cmd.direction) <= p.max_moment + 1e-9).all()
        assert (cmd.power[cmd.kind == 3] >= 0).all()
