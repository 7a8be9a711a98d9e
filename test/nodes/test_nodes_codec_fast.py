"""The serialized-WorldState fast path decodes exactly what rclpy's deserializer does."""

from __future__ import annotations

import math

import numpy as np
import pytest
from psp_ros_msgs.msg import WorldState
from rclpy.serialization import deserialize_message, serialize_message

from psp_ros.experiments.match import Match
from psp_ros.ros.codec import world_state_from_msg, world_state_from_serialized, world_state_to_msg
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import WorldState as DomainState


def same(a: DomainState, b: DomainState) -> None:
    for name in ("cycle", "play_mode", "score", "ball_owner", "mode_cycle"):
        assert getattr(a, name) == getattr(b, name), name
    assert np.float64(a.reward).tobytes() == np.float64(b.reward).tobytes()
    for name in ("ball_pos", "ball_vel", "pos", "vel", "heading"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


@pytest.mark.parametrize("frame_id_length", range(0, 17))
def test_fast_decode_matches_rclpy(frame_id_length: int) -> None:
    match = Match("non-planning", "opp_a", load_sim_config(), 3)
    for _ in range(60 + frame_id_length):
        state = match.step()
    msg = world_state_to_msg(state)
    msg.header.frame_id = "f" * frame_id_length
    if frame_id_length % 3 == 0:  # the ends of the integer fields, a negative zero
        msg.reward = -0.0
        msg.ball_owner = -1
        msg.cycle = 2**32 - 1
    data = serialize_message(msg)
    same(world_state_from_serialized(data),
         world_state_from_msg(deserialize_message(data, WorldState)))
    # Non-finite values are refused by both paths, whatever the frame_id shifts.
    msg.players[21].heading = math.nan
    msg.ball.vx = -math.inf
    data = serialize_message(msg)
    for decode in (world_state_from_serialized,
                   lambda d: world_state_from_msg(deserialize_message(d, WorldState))):
        with pytest.raises(ValueError, match="NaN, infinite or beyond"):
            decode(data)


def test_fast_decode_refuses_bad_play_mode_and_short_data() -> None:
    msg = WorldState()
    msg.play_mode = 200
    with pytest.raises(ValueError, match="200 is not a valid PlayMode"):
        world_state_from_serialized(serialize_message(msg))
    with pytest.raises(ValueError, match=r"serialized WorldState too short \(600 bytes\)"):
        world_state_from_serialized(serialize_message(WorldState())[:600])


# --- the fast encoders: the bytes rclpy's serializer writes, with zero padding -------------
def padding_world_state() -> set[int]:
    """Offsets (from the start, encapsulation header included) of WorldState's padding."""
    body = {13, 14, 15, 21, 22, 23, 76, 77, 78, 79}  # frame_id, play_mode, player 0
    for k in range(21):  # players 1..21: side, unum, then 6 bytes to the next multiple of 8
        body |= set(range(120 + 48 * k + 2, 120 + 48 * k + 8))
    return {4 + o for o in body}


def padding_team_command() -> set[int]:
    body = {5, 6, 7} | {8 + 24 * k + 7 for k in range(11)}
    return {4 + o for o in body}


def same_but_padding(ours: bytes, theirs: bytes, padding: set[int]) -> None:
    """Every byte equal except the padding, which is zero in ours (Fast CDR leaves its
    buffer's old contents there, and no reader looks at it)."""
    assert len(ours) == len(theirs)
    assert [i for i in range(len(ours)) if i not in padding and ours[i] != theirs[i]] == []
    assert all(ours[i] == 0 for i in padding)


def edge_states() -> list[DomainState]:
    match = Match("non-planning", "opp_a", load_sim_config(), 5)
    states = [match.state]
    for n in (1, 59, 140):
        for _ in range(n):
            match.step()
        states.append(match.state)
    edge = match.state.copy()
    edge.pos[3, 0] = math.nan
    edge.pos[21, 1] = -0.0
    edge.vel[0, 1] = math.inf
    edge.heading[11] = -math.inf
    edge.ball_vel[1] = 5e-324  # the smallest subnormal
    edge.ball_pos[0] = -1.7976931348623157e308
    edge.reward = -0.0
    edge.cycle = 2**32 - 1
    edge.mode_cycle = 2**32 - 1
    edge.score = (65535, 0)
    edge.ball_owner = -1
    states.append(edge)
    return states


@pytest.mark.parametrize("index", range(5))
def test_world_state_encoder_writes_what_rclpy_serializes(index: int) -> None:
    from psp_ros.ros.codec import WorldStateEncoder

    state = edge_states()[index]
    encoder = WorldStateEncoder()
    encoder.encode(edge_states()[(index + 1) % 5])  # the buffer is reused: nothing stale
    ours = encoder.encode(state)
    same_but_padding(ours, serialize_message(world_state_to_msg(state)), padding_world_state())
    assert WorldStateEncoder().encode(state) == ours  # a reused buffer keeps nothing
    back = deserialize_message(ours, WorldState)
    if index == 4:  # NaN, inf, 1.8e308: written as rclpy writes them, refused on decoding
        for decode in (lambda: world_state_from_msg(back),
                       lambda: world_state_from_serialized(ours)):
            with pytest.raises(ValueError, match="NaN, infinite or beyond"):
                decode()
    else:
        same(world_state_from_msg(back), world_state_from_serialized(ours))
    assert back.header.stamp.sec == state.cycle // 10
    assert back.header.stamp.nanosec == state.cycle % 10 * 100_000_000
    assert back.header.frame_id == "" and back.sim_time == state.sim_time
    assert [(p.side, p.unum) for p in back.players] == \
        [(i // 11, i % 11 + 1) for i in range(22)]


COMMANDS = [
    (0, 0, 1, 0, 0.0, 0.0),
    (17, 0, 11, 1, 100.0, -3.141592653589793),
    (2**32 - 1, 1, 255, 255, math.nan, math.inf),
    (5, 7, 0, 128, -math.inf, -0.0),
    (123456, 0, 6, 3, 1e6, 5e-324),
]


@pytest.mark.parametrize("values", COMMANDS)
def test_player_command_codec_matches_rclpy(values: tuple) -> None:
    from psp_ros_msgs.msg import PlayerCommand

    from psp_ros.ros.codec import (
        player_command_from_serialized,
        player_command_to_msg,
        player_command_to_serialized,
    )

    ours = player_command_to_serialized(*values)
    theirs = serialize_message(player_command_to_msg(*values))
    same_but_padding(ours, theirs, {11})
    for data in (ours, theirs):
        m = deserialize_message(data, PlayerCommand)
        got = player_command_from_serialized(data)
        want = (m.cycle, m.side, m.unum, m.kind, m.power, m.direction)
        assert np.array(got[4:]).tobytes() == np.array(want[4:]).tobytes()  # NaN, -0.0
        assert got[:4] == want[:4]


def test_team_command_codec_matches_rclpy() -> None:
    from psp_ros_msgs.msg import TeamCommand

    from psp_ros.ros.codec import (
        team_command_from_serialized,
        team_commands_to_msg,
        team_commands_to_serialized,
    )
    from psp_ros.sim.state import Commands

    cmd = Commands.idle(11)
    cmd.kind[:] = [0, 1, 2, 3, 9, 127, -1, -128, 1, 1, 3]
    cmd.power[:] = [0.0, 100.0, math.nan, math.inf, -math.inf, -0.0, 1e6, 5e-324, -100.0,
                    3.5, 42.0]
    cmd.direction[:] = np.linspace(-4.0, 4.0, 11)
    cmd.direction[2] = math.nan
    for cycle, side in ((0, 1), (2**32 - 1, 0), (77, 1)):
        kind_ok = cmd.kind.copy()
        kind_ok[kind_ok < 0] = 0  # a message's uint8 takes no negative kind; ours neither
        ok = Commands(kind_ok, cmd.power.copy(), cmd.direction.copy())
        ours = team_commands_to_serialized(cycle, side, ok)
        theirs = serialize_message(team_commands_to_msg(cycle, side, ok))
        same_but_padding(ours, theirs, padding_team_command())
        for data in (ours, theirs):
            m = deserialize_message(data, TeamCommand)
            got_cycle, got_side, rows = team_command_from_serialized(data)
            assert (got_cycle, got_side) == (m.cycle, m.side)
            want = [(c.cycle, c.side, c.unum, c.kind, c.power, c.direction) for c in m.commands]
            assert [r[:4] for r in rows] == [w[:4] for w in want]
            assert np.array([r[4:] for r in rows]).tobytes() == \
                np.array([w[4:] for w in want]).tobytes()
    with pytest.raises(ValueError):
        team_commands_to_serialized(0, 1, Commands.idle(10))


def test_command_decoders_refuse_garbage_and_fall_back_for_other_encodings() -> None:
    from psp_ros_msgs.msg import PlayerCommand

    from psp_ros.ros.codec import (
        player_command_from_serialized,
        player_command_to_serialized,
        team_command_from_serialized,
    )

    for data in (b"", b"\x00\x01\x00\x00", b"\x00\x01\x00\x00" + bytes(10), b"\xff" * 40):
        with pytest.raises(ValueError):
            player_command_from_serialized(data)
        with pytest.raises(ValueError):
            team_command_from_serialized(data)
    # Big-endian CDR (a peer on another machine could send it): rclpy's deserializer.
    import struct

    big = b"\x00\x00\x00\x00" + struct.pack(">IBBBxdd", 9, 0, 4, 1, 55.5, -1.25)
    m = deserialize_message(big, PlayerCommand)
    assert (m.cycle, m.unum, m.power) == (9, 4, 55.5)
    assert player_command_from_serialized(big) == (9, 0, 4, 1, 55.5, -1.25)
    # Trailing bytes are ignored, as rclpy's deserializer ignores them.
    assert player_command_from_serialized(player_command_to_serialized(3, 0, 2, 1, 1.0, 2.0)
                                          + b"xyz") == (3, 0, 2, 1, 1.0, 2.0)


def test_clock_bytes_match_rclpy() -> None:
    from rosgraph_msgs.msg import Clock

    from psp_ros.ros.codec import clock_to_serialized

    for cycle in (0, 1, 9, 10, 12345, 2**32 - 1):
        c = Clock()
        c.clock.sec, tenths = divmod(cycle, 10)
        c.clock.nanosec = tenths * 100_000_000
        assert clock_to_serialized(cycle) == serialize_message(c)
