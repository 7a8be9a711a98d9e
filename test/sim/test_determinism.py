"""Same seed and commands => the same match, bit for bit; no hidden randomness."""

import numpy as np

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import load_kernels


def _trajectory(seed: int, cycles: int = 600) -> list[bytes]:
    match = Match("non-planning", "opp_a", load_sim_config(), seed)
    out = []
    for _ in range(cycles):
        s = match.step()
        out.append(s.pos.tobytes() + s.vel.tobytes() + s.heading.tobytes()
                   + s.ball_pos.tobytes() + s.ball_vel.tobytes()
                   + bytes([s.play_mode, s.score[0], s.score[1]]))
    return out


def test_same_seed_same_match_bit_for_bit():
    assert _trajectory(7) == _trajectory(7)


def test_different_seed_different_match():
    cfg = load_sim_config()
    start_a, start_b = Match("non-planning", "opp_a", cfg, 7), Match("non-planning", "opp_a",
                                                                     cfg, 8)
    assert np.array_equal(start_a.state.pos, start_b.state.pos)  # same kick-off placement...
    assert _trajectory(7, 200)[-1] != _trajectory(8, 200)[-1]  # ...different noise streams


def test_no_global_rng_is_used():
    np.random.seed(0)
    first = _trajectory(3, 100)
    np.random.seed(12345)
    np.random.rand(1000)
    assert _trajectory(3, 100) == first


def test_load_kernels_leaves_matches_unchanged():
    """The referee node steps a throwaway referee at start-up (sim.referee.load_kernels)."""
    first = _trajectory(7, 300)
    load_kernels(load_sim_config())
    assert _trajectory(7, 300) == first
