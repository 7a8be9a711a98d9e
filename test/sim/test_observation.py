"""Observation noise: off means exact; on means errors that grow with distance, seeded."""

import numpy as np

from psp_ros.sim.config import ObservationNoiseConfig
from psp_ros.sim.observation import observe
from psp_ros.sim.state import N_PLAYERS, PlayMode, WorldState


def _state() -> WorldState:
    pos = np.column_stack([np.linspace(1.0, 60.0, N_PLAYERS), np.zeros(N_PLAYERS)])
    return WorldState(5, PlayMode.PLAY_ON, (1, 0), np.array([30.0, 5.0]), np.zeros(2), pos,
                      np.zeros((N_PLAYERS, 2)), np.zeros(N_PLAYERS), ball_owner=3)


def test_noise_off_returns_the_state_itself():
    s = _state()
    assert observe(s, 0, ObservationNoiseConfig(enabled=False), np.random.default_rng(0)) is s


def test_error_grows_with_distance_and_shared_part_is_exact():
    s = _state()
    cfg = ObservationNoiseConfig(enabled=True)
    errors = []
    for seed in range(50):
        obs = observe(s, 0, cfg, np.random.default_rng(seed))
        errors.append(np.hypot(*(obs.pos - s.pos).T))
        assert np.array_equal(obs.pos[0], s.pos[0])  # the viewer knows where he is
        assert (obs.cycle, obs.play_mode, obs.score, obs.ball_owner) == (5, PlayMode.PLAY_ON,
                                                                          (1, 0), 3)
    mean = np.mean(errors, axis=0)
    near, far = mean[1:6].mean(), mean[-5:].mean()
    assert far > 5 * near > 0.0
    # Log quantisation with q = 0.1: relative error within about +-10 %.
    rel = mean[1:] / np.hypot(*(s.pos[1:] - s.pos[0]).T)
    assert (rel < 0.1).all()


def test_same_seed_same_observation():
    s, cfg = _state(), ObservationNoiseConfig(enabled=True)
    a = observe(s, 4, cfg, np.random.default_rng(9))
    b = observe(s, 4, cfg, np.random.default_rng(9))
    assert np.array_equal(a.pos, b.pos) and np.array_equal(a.ball_pos, b.ball_pos)
