"""Domain <-> message conversions, in process (message objects only, no ROS graph)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from psp_ros_msgs.msg import PlayerCommand, PlayerState, TeamCommand, WorldState

from psp_ros.ros import codec
from psp_ros.sim.state import (
    N_PER_TEAM,
    N_PLAYERS,
    CommandKind,
    Commands,
    PlayMode,
    Side,
    player_index,
)
from psp_ros.sim.state import WorldState as DomainWorldState


def msg_constants(msg_type: type) -> dict[str, int]:
    """The constants a .msg file declares, as rosidl generated them."""
    return dict(type(msg_type).__prepare__(msg_type.__name__, ()))


def distinctive_state(seed: int = 0, cycle: int = 1234) -> DomainWorldState:
    rng = np.random.default_rng(seed)
    return DomainWorldState(
        cycle=cycle,
        play_mode=PlayMode.GOAL_KICK_RIGHT,
        score=(4, 7),
        ball_pos=rng.uniform(-50, 50, 2),
        ball_vel=rng.uniform(-3, 3, 2),
        pos=rng.uniform(-50, 50, (N_PLAYERS, 2)),
        vel=rng.uniform(-1, 1, (N_PLAYERS, 2)),
        heading=rng.uniform(-math.pi, math.pi, N_PLAYERS),
        ball_owner=19,
        reward=-0.37,
        mode_cycle=cycle - 3,
    )


def assert_same_state(got: DomainWorldState, want: DomainWorldState) -> None:
    assert (got.cycle, got.play_mode, got.score) == (want.cycle, want.play_mode, want.score)
    assert (got.ball_owner, got.reward, got.mode_cycle) == (
        want.ball_owner, want.reward, want.mode_cycle)
    assert isinstance(got.play_mode, PlayMode)
    for name in ("ball_pos", "ball_vel", "pos", "vel", "heading"):
        a, b = getattr(got, name), getattr(want, name)
        assert a.dtype == np.float64 and a.shape == b.shape, name
        np.testing.assert_array_equal(a, b, err_msg=name)  # exact; NaN equals NaN


def assert_native_fields(msg: object) -> None:
    """Every leaf is a native int/float/str, as rosidl's field checks require."""
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        if hasattr(value, "get_fields_and_field_types"):
            assert_native_fields(value)
        elif isinstance(value, list):
            for item in value:
                assert_native_fields(item)
        else:
            assert type(value) in (int, float, str), (name, type(value))


# --- the contract: .msg constants match the Python enums ---------------------

def test_play_mode_constants_match_enum() -> None:
    constants = msg_constants(WorldState)
    play_modes = {k: v for k, v in constants.items() if k != "BALL_OWNER_NONE"}
    assert play_modes == {m.name: m.value for m in PlayMode}
    assert constants["BALL_OWNER_NONE"] == -1


def test_side_constants_match_enum() -> None:
    assert msg_constants(PlayerState) == {f"SIDE_{s.name}": s.value for s in Side}


def test_command_kind_constants_match_enum() -> None:
    assert msg_constants(PlayerCommand) == {f"KIND_{k.name}": k.value for k in CommandKind}


def test_fixed_array_sizes_match_domain() -> None:
    assert len(WorldState().players) == N_PLAYERS
    assert len(TeamCommand().commands) == N_PER_TEAM


# --- world state --------------------------------------------------------------

@pytest.mark.parametrize("mode", list(PlayMode))
def test_world_state_round_trip(mode: PlayMode) -> None:
    state = distinctive_state(seed=int(mode))
    state.play_mode = mode
    msg = codec.world_state_to_msg(state)
    assert msg.play_mode == mode.value
    assert_same_state(codec.world_state_from_msg(msg), state)


def test_world_state_msg_fields() -> None:
    state = distinctive_state(cycle=1234)
    msg = codec.world_state_to_msg(state)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (123, 400_000_000)
    assert msg.sim_time == state.sim_time
    assert (msg.score_left, msg.score_right) == (4, 7)
    assert (msg.ball.x, msg.ball.y, msg.ball.vx, msg.ball.vy) == (
        *state.ball_pos.tolist(), *state.ball_vel.tolist())
    for side in Side:
        for unum in range(1, N_PER_TEAM + 1):
            i = player_index(side, unum)
            p = msg.players[i]
            assert (p.side, p.unum) == (side.value, unum)
            assert (p.x, p.y, p.vx, p.vy, p.heading) == (
                *state.pos[i].tolist(), *state.vel[i].tolist(), state.heading[i])
    assert_native_fields(msg)


def test_world_state_reused_msg_is_fully_overwritten() -> None:
    msg = codec.world_state_to_msg(distinctive_state(seed=1, cycle=50))
    second = distinctive_state(seed=2, cycle=51)
    second.ball_owner = -1
    second.play_mode = PlayMode.PLAY_ON
    assert codec.world_state_to_msg(second, msg) is msg
    assert msg.ball_owner == WorldState.BALL_OWNER_NONE
    assert_same_state(codec.world_state_from_msg(msg), second)


def test_world_state_keeps_the_sign_of_zero() -> None:
    state = distinctive_state()
    state.heading[20] = -0.0
    got = codec.world_state_from_msg(codec.world_state_to_msg(state))
    assert_same_state(got, state)
    assert math.copysign(1.0, got.heading[20]) == -1.0


def _spoil(state: DomainWorldState, where: str, value: float) -> None:
    if where == "reward":
        state.reward = value
    else:
        getattr(state, where).flat[1 if where.startswith("ball") else 7] = value


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 1e308, -1.0001e9])
@pytest.mark.parametrize("where", ["pos", "vel", "heading", "ball_pos", "ball_vel", "reward"])
def test_a_world_state_no_referee_would_send_is_refused_on_both_paths(where, value) -> None:
    """NaN, inf or a value beyond 1e9 anywhere a brain reads (the reward: any finite
    value): a ValueError (the node drops and counts the message), not a brain that
    overflows or divides by NaN."""
    if where == "reward" and math.isfinite(value):
        value = np.nan if value > 0 else -np.inf
    state = distinctive_state()
    _spoil(state, where, value)
    with pytest.raises(ValueError, match="NaN, infinite or beyond"):
        codec.world_state_from_msg(codec.world_state_to_msg(state))
    with pytest.raises(ValueError, match="NaN, infinite or beyond"):
        codec.world_state_from_serialized(codec.WorldStateEncoder().encode(state))


@pytest.mark.parametrize("owner", [-2, 22, 300])
def test_a_ball_owner_that_is_no_player_is_refused_on_both_paths(owner: int) -> None:
    state = distinctive_state()
    state.ball_owner = owner
    for decode in (lambda: codec.world_state_from_msg(codec.world_state_to_msg(state)),
                   lambda: codec.world_state_from_serialized(
                       codec.WorldStateEncoder().encode(state))):
        with pytest.raises(ValueError, match=f"WorldState with ball_owner {owner} \\(a "
                                             f"player index 0..21, or -1\\)"):
            decode()
    for owner in (-1, 0, 21):  # nobody, and both ends of the players
        state.ball_owner = owner
        assert codec.world_state_from_serialized(
            codec.WorldStateEncoder().encode(state)).ball_owner == owner


def test_the_limit_itself_and_a_large_reward_are_accepted() -> None:
    state = distinctive_state()
    state.pos[3] = (codec.MAX_ABS_VALUE, -codec.MAX_ABS_VALUE)
    state.vel[5] = (12_014.0, 0.0)  # a player far off the pitch is still a state
    state.reward = 1e12  # RewardConfig does not bound goal_for
    assert_same_state(codec.world_state_from_serialized(codec.WorldStateEncoder().encode(state)),
                      state)


def test_bytes_that_are_no_world_state_are_a_value_error() -> None:
    junk = bytes(range(255, -1, -1)) * 12  # not CDR_LE: rclpy's deserializer refuses it
    with pytest.raises(ValueError, match=r"undecodable WorldState \(3072 bytes\)"):
        codec.world_state_from_serialized(junk)


def test_world_state_from_msg_owns_its_arrays() -> None:
    msg = codec.world_state_to_msg(distinctive_state())
    got = codec.world_state_from_msg(msg)
    got.pos[0] = (99.0, 99.0)
    assert msg.players[0].x != 99.0
    assert not np.shares_memory(got.pos, got.vel)


def test_unknown_play_mode_raises() -> None:
    msg = codec.world_state_to_msg(distinctive_state())
    msg.play_mode = 200
    with pytest.raises(ValueError):
        codec.world_state_from_msg(msg)


# --- commands -----------------------------------------------------------------

@pytest.mark.parametrize("side", list(Side))
@pytest.mark.parametrize("kind", list(CommandKind))
def test_player_command_round_trip(side: Side, kind: CommandKind) -> None:
    msg = codec.player_command_to_msg(812, side, 10, kind, -37.5, 1.25)
    assert (msg.cycle, msg.side, msg.unum, msg.kind) == (812, side.value, 10, kind.value)
    assert_native_fields(msg)
    assert codec.command_from_msg(msg) == (side.value, 10, kind.value, -37.5, 1.25)


def test_command_from_msg_does_not_validate() -> None:
    msg = PlayerCommand(side=9, unum=0, kind=77, power=math.inf, direction=math.nan)
    side, unum, kind, power, direction = codec.command_from_msg(msg)
    assert (side, unum, kind, power) == (9, 0, 77, math.inf)
    assert math.isnan(direction)


def test_team_commands_round_trip() -> None:
    commands = Commands.idle()
    for i in range(N_PER_TEAM):
        commands.set(i, CommandKind(i % 4), -90.0 + 17.1 * i, -3.0 + 0.55 * i)
    msg = codec.team_commands_to_msg(4321, Side.RIGHT, commands)
    assert (msg.cycle, msg.side) == (4321, Side.RIGHT.value)
    for i, c in enumerate(msg.commands):
        assert (c.cycle, c.side, c.unum) == (4321, Side.RIGHT.value, i + 1)
    assert_native_fields(msg)

    got = codec.team_commands_from_msg(msg)
    assert got.kind.dtype == np.int8
    for name in ("kind", "power", "direction"):
        np.testing.assert_array_equal(getattr(got, name), getattr(commands, name))


def test_team_commands_reused_msg() -> None:
    msg = codec.team_commands_to_msg(1, Side.LEFT, Commands.idle())
    commands = Commands.idle()
    commands.set(4, CommandKind.KICK, 100.0, -0.5)
    assert codec.team_commands_to_msg(2, Side.RIGHT, commands, msg) is msg
    assert (msg.commands[4].kind, msg.commands[4].cycle, msg.commands[4].side) == (
        CommandKind.KICK.value, 2, Side.RIGHT.value)
    np.testing.assert_array_equal(codec.team_commands_from_msg(msg).power, commands.power)


def test_team_commands_wrong_length_raises() -> None:
    with pytest.raises(ValueError, match="11"):
        codec.team_commands_to_msg(0, Side.LEFT, Commands.idle(N_PLAYERS))


def test_team_commands_unknown_kind_stays_invalid() -> None:
    msg = codec.team_commands_to_msg(0, Side.LEFT, Commands.idle())
    msg.commands[0].kind = 200
    kind = codec.team_commands_from_msg(msg).kind[0]
    assert kind not in {k.value for k in CommandKind}
