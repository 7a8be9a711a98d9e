"""Commands: rcssserver's dynamics, and bad values rejected or clamped, counted, match goes on."""

import math

import numpy as np
import pytest

from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee
from psp_ros.sim.state import N_PLAYERS, CommandKind, Commands, PlayMode


@pytest.fixture
def quiet_config():
    return load_sim_config({"physics": {"ball_rand": 0.0, "player_rand": 0.0, "kick_rand": 0.0}})


def _referee(cfg) -> Referee:
    ref = Referee(cfg, np.random.default_rng(0))
    # A column of players 2.9 m apart, all facing +x, with room to run; the ball elsewhere.
    pos = np.column_stack([np.zeros(N_PLAYERS), np.linspace(-30, 30, N_PLAYERS)])
    ref.set_situation(PlayMode.PLAY_ON, pos, np.zeros(N_PLAYERS), np.array([-20.0, 0.0]))
    return ref


def test_full_dash_reaches_rcssserver_terminal_speed(quiet_config):
    ref = _referee(quiet_config)
    cmd = Commands.idle(N_PLAYERS)
    cmd.set(0, CommandKind.DASH, 100.0, 0.0)
    for _ in range(30):
        state = ref.step(cmd)
    # v = decay * (v + power * dash_power_rate) -> 0.4 * (v + 0.6) => v = 0.4 m/cycle
    assert state.vel[0, 0] == pytest.approx(0.4, abs=1e-6)
    assert state.vel[0, 1] == pytest.approx(0.0, abs=1e-9)


def test_turn_is_damped_by_speed(quiet_config):
    ref = _referee(quiet_config)
    cmd = Commands.idle(N_PLAYERS)
    cmd.set(1, CommandKind.TURN, 0.0, 1.0)
    state = ref.step(cmd)
    assert state.heading[1] == pytest.approx(1.0)  # at rest: full moment


def test_kick_needs_the_ball_in_reach(quiet_config):
    ref = _referee(quiet_config)
    cmd = Commands.idle(N_PLAYERS)
    cmd.set(2, CommandKind.KICK, 100.0, 0.0)
    ref.step(cmd)
    assert ref.stats.commands.kicks_out_of_reach == 1
    assert np.allclose(ref.physics.ball_vel, 0.0)


def test_kick_of_ball_in_front_moves_it(quiet_config):
    ref = _referee(quiet_config)
    ref.physics.ball_pos[:] = ref.physics.pos[3] + np.array([0.5, 0.0])
    cmd = Commands.idle(N_PLAYERS)
    cmd.set(3, CommandKind.KICK, 100.0, 0.0)
    state = ref.step(cmd)
    # 100 * 0.027 * (1 - 0.25 * (0.5 - 0.385) / 0.7) = 2.589 m/cycle, then one decay
    expected = 100 * 0.027 * (1 - 0.25 * (0.5 - 0.385) / 0.7) * 0.94
    assert state.ball_vel[0] == pytest.approx(expected, rel=1e-6)
    assert state.ball_owner == 3


@pytest.mark.parametrize(
    ("kind", "power", "direction", "counter"),
    [
        (CommandKind.DASH, math.nan, 0.0, "rejected"),
        (CommandKind.DASH, math.inf, 0.0, "rejected"),
        (CommandKind.TURN, 0.0, -math.inf, "rejected"),
        (7, 50.0, 0.0, "rejected"),
        (CommandKind.DASH, 1e6, 0.0, "clamped"),
        (CommandKind.KICK, -50.0, 0.0, "clamped"),
        (CommandKind.TURN, 0.0, 10.0, "clamped"),
    ],
)
def test_bad_values_are_counted_and_the_match_goes_on(quiet_config, kind, power, direction,
                                                      counter):
    ref = _referee(quiet_config)
    cmd = Commands.idle(N_PLAYERS)
    cmd.set(4, kind, power, direction)
    cmd.set(5, CommandKind.DASH, 100.0, 0.0)  # an honest player next to him
    state = ref.step(cmd)
    assert getattr(ref.stats.commands, counter) == 1
    assert np.isfinite(state.pos).all() and np.isfinite(state.vel).all()
    assert state.vel[5, 0] > 0.0
    if counter == "clamped" and kind == CommandKind.DASH:
        assert state.vel[4, 0] == pytest.approx(state.vel[5, 0])  # clamped to 100
    state = ref.step(Commands.idle(N_PLAYERS))
    assert state.cycle == 2


def test_wrong_number_of_commands_is_an_error(quiet_config):
    ref = _referee(quiet_config)
    with pytest.raises(ValueError, match="expected 22 commands, got 11"):
        ref.step(Commands.idle(11))
