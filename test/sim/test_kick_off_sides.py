"""After a goal, every player takes a kick-off slot on his own wing (no pitch crossing)."""

from dataclasses import replace

import numpy as np

from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, Commands, PlayMode
from psp_ros.teams.non_planning import ATTACKING
from psp_ros.teams.opponents import OppA


def test_players_keep_their_wing_at_the_kick_off_after_a_goal():
    cfg = load_sim_config()
    cfg = replace(cfg, physics=replace(cfg.physics, ball_rand=0.0))
    ref = Referee(cfg, np.random.default_rng(0))
    # Both teams in their own shapes, attacking; OppA's index 8 plays on its right wing
    # (our left), where the kick-off formation's slot 8 is on the other wing.
    ours = np.array(ATTACKING.formation) + np.array([30.0, 0.0])
    theirs = -np.array(OppA.style.formation)
    before = np.vstack([ours, theirs])
    heading = np.r_[np.zeros(N_PER_TEAM), np.full(N_PER_TEAM, np.pi)]
    ref.set_situation(PlayMode.PLAY_ON, before, heading, np.array([50.0, 0.0]),
                      np.array([2.5, 0.0]), ball_owner=9)
    while ref.play_mode is not PlayMode.KICK_OFF_RIGHT:
        ref.step(Commands.idle(N_PLAYERS))
        assert ref.cycle < 200, "no kick-off after the goal"
    after = ref.physics.pos.copy()
    slots = np.array(cfg.kickoff_formation)
    for team, own_before, own_after in ((0, before[:11], after[:11]),
                                        (1, -before[11:], -after[11:])):
        # Each slot used once, the keeper in goal.
        assert sorted(map(tuple, own_after.round(6))) == sorted(map(tuple, slots.round(6)))
        assert tuple(own_after[0]) == tuple(slots[0])
        # Left to right across the pitch, the order of the field players is kept.
        order_before = np.lexsort((own_before[1:, 0], own_before[1:, 1]))
        y_after = own_after[1:, 1][order_before]
        assert np.all(np.diff(y_after) >= 0), (team, y_after)
    # OppA's right-wing midfielder (index 8, at y = +27 in our frame) stays on that wing.
    assert after[N_PER_TEAM + 8, 1] > 0


def test_the_first_kick_off_uses_the_formation_slots_in_order():
    cfg = load_sim_config()
    ref = Referee(cfg, np.random.default_rng(0))
    slots = np.array(cfg.kickoff_formation)
    assert np.array_equal(ref.physics.pos[:N_PER_TEAM], slots)
    assert np.array_equal(ref.physics.pos[N_PER_TEAM:], -slots)
