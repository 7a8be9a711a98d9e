"""The compiled hot loops against a plain numpy formulation of the same maths."""

import numpy as np
import pytest

from psp_ros.sim.config import load_sim_config
from psp_ros.sim.physics import wrap_angle
from psp_ros.sim.state import N_PLAYERS, Commands, PlayMode, WorldState
from psp_ros.skills import TeamView, go_to
from psp_ros.skills.core import _COS_TURN, HORIZON


def _random_state(rng) -> WorldState:
    return WorldState(
        0, PlayMode.PLAY_ON, (0, 0), rng.uniform(-50, 50, 2), rng.uniform(-2.5, 2.5, 2),
        rng.uniform([-52, -34], [52, 34], (N_PLAYERS, 2)), rng.uniform(-1, 1, (N_PLAYERS, 2)),
        rng.uniform(-np.pi, np.pi, N_PLAYERS))


def _reference_reach(state: WorldState, cfg) -> tuple[np.ndarray, np.ndarray]:
    p = cfg.physics
    t = np.arange(HORIZON + 1, dtype=float)
    factor = (1.0 - p.ball_decay**t) / (1.0 - p.ball_decay)
    half = np.array([cfg.pitch.half_length + 1.0, cfg.pitch.half_width + 1.0])
    path = np.clip(state.ball_pos + factor[:, None] * state.ball_vel, -half, half)
    d = path[None, :HORIZON, :] - state.pos[:, None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    along = d[..., 0] * np.cos(state.heading)[:, None] + d[..., 1] * np.sin(state.heading)[:, None]
    need = (along < _COS_TURN * dist) + np.maximum(0.0, dist - (p.kickable_distance - 0.2)) \
        / p.player_speed_max
    ok = need <= t[None, :HORIZON]
    return path, np.where(ok.any(axis=1), ok.argmax(axis=1), HORIZON)


@pytest.mark.parametrize("seed", range(20))
def test_reach_prediction_matches_numpy(seed):
    cfg = load_sim_config()
    state = _random_state(np.random.default_rng(seed))
    view = TeamView.build(state, cfg)
    path, reach = _reference_reach(state, cfg)
    assert np.allclose(view.ball_path, path, rtol=0, atol=1e-12)
    assert np.array_equal(view.reach_cycles, reach)
    d = state.pos - state.ball_pos
    kickable = np.hypot(d[:, 0], d[:, 1]) <= cfg.physics.kickable_distance
    assert np.array_equal(view.kickable, kickable)


@pytest.mark.parametrize("seed", range(20))
def test_go_to_matches_numpy(seed):
    cfg = load_sim_config()
    rng = np.random.default_rng(100 + seed)
    state = _random_state(rng)
    view = TeamView.build(state, cfg)
    idx = np.arange(11)
    targets = state.pos[idx] + rng.normal(0, 3, (11, 2))
    power = rng.uniform(20, 100, 11)
    tol = np.full(11, 0.6)
    cmd = Commands.idle()
    go_to(view, idx, targets, cmd, power=power, tolerance=tol)
    d = targets - state.pos[idx]
    dist = np.hypot(d[:, 0], d[:, 1])
    ang = wrap_angle(np.arctan2(d[:, 1], d[:, 0]) - state.heading[idx])
    gain = 1.0 + cfg.physics.inertia_moment * np.hypot(state.vel[idx, 0], state.vel[idx, 1])
    want_kind = np.where(dist <= tol, 0, np.where(np.abs(ang) > 0.35, 2, 1))
    assert np.array_equal(cmd.kind, want_kind)
    dash = want_kind == 1
    assert np.allclose(cmd.power[dash], np.minimum(power, 25 + 60 * dist)[dash])
    turn = want_kind == 2
    assert np.allclose(cmd.direction[turn], np.clip(ang * gain, -np.pi, np.pi)[turn])


@pytest.mark.parametrize("seed", range(10))
def test_formation_kernel_is_the_numpy_expression_bit_for_bit(seed):
    # The kernel replaced np.minimum(np.maximum(base + shift * ball, lo), hi) with the
    # keeper's row unshifted; matches replayed from before must stay identical.
    from psp_ros.skills.kernels import shift_formation

    rng = np.random.default_rng(300 + seed)
    base = rng.uniform([-52, -34], [52, 34], (11, 2))
    shift = rng.uniform(0.0, 1.0, 2)
    ball = rng.uniform([-60, -40], [60, 40], 2)  # beyond the pitch too: the clip bites
    lo, hi = np.array([-51.5, -33.0]), np.array([50.5, 33.0])
    want = base + shift * ball
    want[0] = base[0]
    want = np.minimum(np.maximum(want, lo), hi)
    out = np.empty((11, 2))
    shift_formation(base, shift, ball, lo, hi, 0, out)
    assert out.tobytes() == want.tobytes()


def test_a_view_is_built_once_per_state_and_config_object():
    """Player nodes composed in one process share the world state and the config: the
    second node gets the first one's view. Any other state (a copy, the mirrored one,
    the next cycle) gets its own view, computed afresh."""
    cfg = load_sim_config()
    rng = np.random.default_rng(5)
    a, b = _random_state(rng), _random_state(rng)
    view = TeamView.build(a, cfg)
    assert TeamView.build(a, cfg) is view
    copy = a.copy()
    again = TeamView.build(copy, cfg)
    assert again is not view and again.state is copy
    other = TeamView.build(b, cfg)
    assert other.state is b
    fresh = TeamView._compute(b, cfg)
    for got, want in ((other.ball_path, fresh.ball_path),
                      (other.reach_cycles, fresh.reach_cycles),
                      (other.kickable, fresh.kickable)):
        assert got.tobytes() == want.tobytes()
    assert TeamView.build(a, cfg) is not view  # no longer the last one: built again
    # An equal config that is another object shares nothing (so the players process
    # loads its config once: psp_ros.ros.player_node.sim_config).
    assert TeamView.build(a, load_sim_config()) is not TeamView.build(a, cfg)
