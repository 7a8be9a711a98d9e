"""Conversions between the domain types of ``psp_ros.sim.state`` and psp_ros_msgs.

Both sides use the same frame and units (see ``psp_ros.sim.state``), so the codec
only copies values; it never transforms them. Commands are not validated here: the
world rejects or clamps bad ones. A world state is, on decoding: its values must be
finite and in range (``check_values``), since every brain reads it.

These functions run once per cycle per topic, and in lockstep training far more
often than the 10 Hz of real time, so they are written for speed: numpy arrays
cross as one ``tolist()`` each, and a message can be passed in to be refilled
instead of allocating 22 nested messages per cycle. Message fields are always
given native ``int``/``float`` values, so they also pass rosidl's optional field
checks (``ROS_PYTHON_CHECK_FIELDS=1``).
"""

from __future__ import annotations

import functools
import math
import struct
from operator import attrgetter
from typing import NamedTuple

import numpy as np
from psp_ros_msgs.msg import PlayerCommand, TeamCommand, WorldState

from psp_ros.sim.state import CYCLES_PER_SECOND, N_PER_TEAM, N_PLAYERS, UNUMS, Commands, PlayMode
from psp_ros.sim.state import WorldState as DomainWorldState

_NANOSECONDS_PER_CYCLE = 1_000_000_000 // CYCLES_PER_SECOND

# (side, unum) of each player index 0..21: index = side * 11 + unum - 1.
_SIDE_UNUM = tuple((i // N_PER_TEAM, i % N_PER_TEAM + 1) for i in range(N_PLAYERS))
_UNUMS = tuple(UNUMS)

_player_values = attrgetter("x", "y", "vx", "vy", "heading")
_command_values = attrgetter("kind", "power", "direction")


def sim_time(cycle: int) -> tuple[int, int]:
    """The simulated time of ``cycle`` as (sec, nanosec), exact: every stamp the nodes
    write and /clock use it, so a bag's messages share one time line."""
    seconds, tenths = divmod(int(cycle), CYCLES_PER_SECOND)
    return seconds, tenths * _NANOSECONDS_PER_CYCLE


def world_state_to_msg(state: DomainWorldState, msg: WorldState | None = None) -> WorldState:
    """Fill ``msg`` (or a new WorldState message) from a domain world state.

    The header stamp is the simulated time of ``state.cycle`` (0.1 s per cycle),
    computed in integers so it is exact. ``state.extra`` has no message field and
    is not carried.
    """
    if msg is None:
        msg = WorldState()
    cycle = int(state.cycle)
    stamp = msg.header.stamp
    stamp.sec, stamp.nanosec = sim_time(cycle)
    msg.cycle = cycle
    msg.play_mode = int(state.play_mode)
    msg.mode_cycle = int(state.mode_cycle)
    msg.score_left = int(state.score[0])
    msg.score_right = int(state.score[1])
    msg.sim_time = float(state.sim_time)
    ball = msg.ball
    ball.x, ball.y = state.ball_pos.tolist()
    ball.vx, ball.vy = state.ball_vel.tolist()
    msg.ball_owner = int(state.ball_owner)
    msg.reward = float(state.reward)
    for p, (side, unum), (x, y), (vx, vy), heading in zip(
        msg.players, _SIDE_UNUM, state.pos.tolist(), state.vel.tolist(),
        state.heading.tolist(), strict=True,
    ):
        p.side = side
        p.unum = unum
        p.x = x
        p.y = y
        p.vx = vx
        p.vy = vy
        p.heading = heading
    return msg


# NaN, inf and values near the float limit (1e308 squares to inf) come from a broken or
# hostile publisher, and would take the brains that read them down. An honest referee
# stays far below this bound: players are not fenced in, but one dashing away for a
# whole match would still be some 1e5 m out.
MAX_ABS_VALUE = 1e9


def check_values(players: np.ndarray, ball: np.ndarray, reward: float) -> None:
    """Raise ValueError unless every player value (x, y, vx, vy, heading) and every ball
    value is finite and within ``MAX_ABS_VALUE``, and the reward is finite."""
    # One comparison per array: a NaN fails ``<=`` as inf and 1e308 do.
    if not (np.abs(players).max() <= MAX_ABS_VALUE and np.abs(ball).max() <= MAX_ABS_VALUE
            and math.isfinite(reward)):
        raise ValueError(f"WorldState with a value that is NaN, infinite or beyond "
                         f"+-{MAX_ABS_VALUE:g} (players, ball or reward): not from a referee")


def _bad_owner(owner: int) -> ValueError:
    return ValueError(f"WorldState with ball_owner {owner} (a player index 0..{N_PLAYERS - 1}, "
                      f"or -1): not from a referee")


def world_state_from_msg(msg: WorldState) -> DomainWorldState:
    """A new domain world state (owning fresh arrays) from a WorldState message.

    Players are taken in array order (index = side * 11 + unum - 1, the message
    contract); their ``side``/``unum`` fields are not consulted. ``sim_time`` and
    the header are not read either: the domain derives them from ``cycle``.
    Raises ValueError for a play mode that is not a PlayMode, or values no referee
    sends (``check_values``).
    """
    players = np.array([_player_values(p) for p in msg.players], dtype=np.float64)
    ball = msg.ball
    check_values(players, np.array((ball.x, ball.y, ball.vx, ball.vy)), msg.reward)
    if not -1 <= msg.ball_owner < N_PLAYERS:
        raise _bad_owner(msg.ball_owner)
    return DomainWorldState(
        cycle=msg.cycle,
        play_mode=PlayMode(msg.play_mode),
        score=(msg.score_left, msg.score_right),
        ball_pos=np.array((ball.x, ball.y)),
        ball_vel=np.array((ball.vx, ball.vy)),
        pos=players[:, 0:2].copy(),
        vel=players[:, 2:4].copy(),
        heading=players[:, 4].copy(),
        ball_owner=msg.ball_owner,
        reward=msg.reward,
        mode_cycle=msg.mode_cycle,
    )


def player_command_to_msg(
    cycle: int,
    side: int,
    unum: int,
    kind: int,
    power: float = 0.0,
    direction: float = 0.0,
    msg: PlayerCommand | None = None,
) -> PlayerCommand:
    """Fill ``msg`` (or a new PlayerCommand) with one player's command for ``cycle``.

    ``side`` and ``kind`` take the ``Side``/``CommandKind`` enums or their values.
    """
    if msg is None:
        msg = PlayerCommand()
    msg.cycle = int(cycle)
    msg.side = int(side)
    msg.unum = int(unum)
    msg.kind = int(kind)
    msg.power = float(power)
    msg.direction = float(direction)
    return msg


def command_from_msg(msg: PlayerCommand) -> tuple[int, int, int, float, float]:
    """``(side, unum, kind, power, direction)`` of a PlayerCommand, as raw values.

    Not validated and not converted to enums: an unknown side or kind is left for
    the world to reject and count.
    """
    return msg.side, msg.unum, msg.kind, msg.power, msg.direction


def team_commands_to_msg(
    cycle: int, side: int, commands: Commands, msg: TeamCommand | None = None
) -> TeamCommand:
    """Fill ``msg`` (or a new TeamCommand) with a team's 11 commands for ``cycle``.

    ``commands[i]`` is the command of uniform number ``i + 1``. Raises ValueError
    unless ``commands`` holds exactly 11 entries.
    """
    if len(commands) != N_PER_TEAM:
        raise ValueError(f"a team command holds {N_PER_TEAM} commands, got {len(commands)}")
    if msg is None:
        msg = TeamCommand()
    cycle = int(cycle)
    side = int(side)
    msg.cycle = cycle
    msg.side = side
    for c, unum, kind, power, direction in zip(
        msg.commands, _UNUMS, commands.kind.tolist(), commands.power.tolist(),
        commands.direction.tolist(), strict=True,
    ):
        c.cycle = cycle
        c.side = side
        c.unum = unum
        c.kind = kind
        c.power = power
        c.direction = direction
    return msg


def team_commands_from_msg(msg: TeamCommand) -> Commands:
    """The 11 commands of a TeamCommand as a new ``Commands`` (index i = unum i + 1).

    Not validated: a kind above 127 wraps to a negative int8, which the world
    rejects like any other unknown kind.
    """
    values = [_command_values(c) for c in msg.commands]
    kinds, powers, directions = zip(*values, strict=True)
    return Commands(
        np.array(kinds, dtype=np.uint8).astype(np.int8),
        np.array(powers, dtype=np.float64),
        np.array(directions, dtype=np.float64),
    )


# --- fast path: a serialized WorldState straight into the domain ------------------------
# rclpy builds 22 nested Python message objects per WorldState (~0.1-0.3 ms), which in
# lockstep is paid by every player node every cycle. The CDR layout of WorldState.msg is
# fixed but for the length of header.frame_id, so the domain arrays can be read from the
# bytes directly with numpy. Only plain little-endian CDR (XCDR1, what rmw_fastrtps
# sends) takes the fast path; anything else goes through rclpy's deserializer.
_CDR_LE = b"\x00\x01"
_PLAYER_SIZE = 48  # uint8 side, uint8 unum, pad to 8, five float64
_F8 = np.dtype("<f8")


def _align(offset: int, n: int) -> int:
    return (offset + n - 1) & -n


class _WorldStateLayout(NamedTuple):
    """Offsets of a serialized WorldState's fields, after the encapsulation header."""

    cycle: int  # uint32 cycle, uint8 play_mode
    mode_cycle: int  # uint32 mode_cycle, uint16 score_left, uint16 score_right
    head: int  # float64 sim_time, ball x, y, vx, vy
    owner: int  # int16 ball_owner
    first: int  # player 0: uint8 side, uint8 unum
    first_floats: int  # player 0: five float64 (pos, vel, heading)
    rest: int  # players 1..21: side at rest + 48 k, their floats 8 bytes further
    reward: int  # float64 reward
    size: int


@functools.lru_cache(maxsize=8)
def _ws_layout(frame_len: int) -> _WorldStateLayout:
    """The layout for a header.frame_id of ``frame_len`` bytes (with its NUL): everything
    after it is fixed, but for the alignment the frame_id's length shifts."""
    cycle = _align(12 + frame_len, 4)  # stamp (8), frame_id length (4), frame_id
    mode_cycle = _align(cycle + 5, 4)
    head = _align(mode_cycle + 8, 8)
    owner = head + 40
    first = owner + 2
    first_floats = _align(first + 2, 8)
    rest = first_floats + 40
    reward = rest + (N_PLAYERS - 1) * _PLAYER_SIZE
    return _WorldStateLayout(cycle, mode_cycle, head, owner, first, first_floats, rest,
                             reward, reward + 8)


def world_state_from_serialized(data: bytes) -> DomainWorldState:
    """A domain world state from a serialized WorldState (a raw subscription's bytes).

    Same result as ``world_state_from_msg(deserialize_message(data, WorldState))``,
    bit for bit, in a fraction of the time. Raises ValueError for a play mode that
    is not a PlayMode, a message too short for its layout or not a WorldState at all,
    or values no referee sends (``check_values``).
    """
    if data[:2] != _CDR_LE or len(data) < 16:
        from rclpy.serialization import deserialize_message

        try:
            msg = deserialize_message(data, WorldState)
        except Exception as exc:  # rclpy's RMWError: not a WorldState at all
            raise ValueError(f"undecodable WorldState ({len(data)} bytes): "
                             f"{' '.join(str(exc).split())[:160]}") from None
        return world_state_from_msg(msg)
    buf = memoryview(data)[4:]  # CDR alignment counts from after the encapsulation header
    (frame_len,) = _U32.unpack_from(buf, 8)
    at = _ws_layout(frame_len)
    if len(buf) < at.size:  # so a short message is a ValueError, not struct.error
        raise ValueError(f"serialized WorldState too short ({len(data)} bytes)")
    cycle, play_mode = _U32_U8.unpack_from(buf, at.cycle)
    mode_cycle, score_left, score_right = _U32_U16_U16.unpack_from(buf, at.mode_cycle)
    head = np.frombuffer(buf, _F8, 5, at.head)  # sim_time, ball x, y, vx, vy
    (ball_owner,) = _I16.unpack_from(buf, at.owner)
    players = np.empty((N_PLAYERS, 5))
    players[0] = np.frombuffer(buf, _F8, 5, at.first_floats)
    players[1:] = np.ndarray((N_PLAYERS - 1, 5), _F8, buf, at.rest + 8, (_PLAYER_SIZE, 8))
    (reward,) = _F64.unpack_from(buf, at.reward)
    if play_mode >= len(_PLAY_MODES):
        PlayMode(play_mode)  # raises the ValueError that names the value
    check_values(players, head[1:], reward)
    if not -1 <= ball_owner < N_PLAYERS:
        raise _bad_owner(ball_owner)
    return DomainWorldState(
        cycle=cycle,
        play_mode=_PLAY_MODES[play_mode],
        score=(score_left, score_right),
        ball_pos=head[1:3].copy(),
        ball_vel=head[3:5].copy(),
        pos=players[:, 0:2].copy(),
        vel=players[:, 2:4].copy(),
        heading=players[:, 4].copy(),
        ball_owner=ball_owner,
        reward=reward,
        mode_cycle=mode_cycle,
    )


_PLAY_MODES = tuple(PlayMode)  # value -> member (declared in value order:)
assert all(m.value == v for v, m in enumerate(_PLAY_MODES))
_U32 = struct.Struct("<I")
_U32_U8 = struct.Struct("<IB")
_U32_U16_U16 = struct.Struct("<IHH")
_I16 = struct.Struct("<h")
_F64 = struct.Struct("<d")


# --- fast path: the referee's and the players' messages straight to CDR bytes -----------
# rclpy.Publisher.publish takes ``bytes`` as an already serialized message
# (publish_raw), which skips building the nested Python message and converting it to C.
# These encoders write plain little-endian CDR (XCDR1), exactly what rmw_fastrtps's
# serializer writes for these types, except that our alignment padding is always zero
# (Fast CDR leaves whatever was in its buffer there; receivers never read it). The
# tests compare every other byte with rclpy.serialization.serialize_message.
_CDR_HEADER = b"\x00\x01\x00\x00"  # encapsulation CDR_LE, options 0
# WorldState with an empty frame_id (its length 1: the NUL alone).
_WS = _ws_layout(1)
_WS_HEAD = struct.Struct("<iIIxxxxIB3xIHHd4dh")  # stamp, frame len 1 + NUL + pad, ..., owner
assert _WS_HEAD.size == _WS.first  # the struct and the layout agree
_PC = struct.Struct("<4sIBBBxdd")  # PlayerCommand: cycle, side, unum, kind, power, direction
_TC_HEAD = struct.Struct("<4sIB3x")  # TeamCommand: cycle, side; then 11 PlayerCommands
_TC_CMD = struct.Struct("<IBBBxdd")
_TC = struct.Struct(_TC_HEAD.format + _TC_CMD.format[1:] * N_PER_TEAM)  # the whole message
_TC_SIZE = _TC.size  # with the encapsulation header
_CLOCK = struct.Struct("<4siI")


class WorldStateEncoder:
    """Serializes domain world states to WorldState CDR bytes, reusing one buffer.

    ``encode(state)`` gives the same message as ``serialize_message(world_state_to_msg(
    state))`` (header stamp, empty frame_id, side and unum of every player by index),
    in about a tenth of the time. Integer fields out of their message type's range
    raise ``struct.error`` (the message would refuse them too).
    """

    def __init__(self) -> None:
        buf = bytearray(4 + _WS.size)
        buf[:4] = _CDR_HEADER
        self._buf = buf
        body = memoryview(buf)[4:]
        self._body = body
        for i, (side, unum) in enumerate(_SIDE_UNUM):
            at = _WS.first if i == 0 else _WS.rest + (i - 1) * _PLAYER_SIZE
            body[at] = side
            body[at + 1] = unum
        self._p0 = np.ndarray((5,), _F8, body, _WS.first_floats)
        rest = np.ndarray((N_PLAYERS - 1, 5), _F8, body, _WS.rest + 8, (_PLAYER_SIZE, 8))
        self._rest_pos = rest[:, 0:2]
        self._rest_vel = rest[:, 2:4]
        self._rest_heading = rest[:, 4]

    def encode(self, state: DomainWorldState) -> bytes:
        cycle = int(state.cycle)
        seconds, nanoseconds = sim_time(cycle)
        (bx, by), (bvx, bvy) = state.ball_pos.tolist(), state.ball_vel.tolist()
        body = self._body
        _WS_HEAD.pack_into(
            body, 0, seconds, nanoseconds, 1, cycle,
            int(state.play_mode), int(state.mode_cycle), int(state.score[0]),
            int(state.score[1]), float(state.sim_time), bx, by, bvx, bvy,
            int(state.ball_owner))
        pos, vel, heading = state.pos, state.vel, state.heading
        p0 = self._p0
        p0[0:2] = pos[0]
        p0[2:4] = vel[0]
        p0[4] = heading[0]
        self._rest_pos[...] = pos[1:]
        self._rest_vel[...] = vel[1:]
        self._rest_heading[...] = heading[1:]
        _F64.pack_into(body, _WS.reward, float(state.reward))
        return bytes(self._buf)


def player_command_to_serialized(cycle: int, side: int, unum: int, kind: int,
                                 power: float = 0.0, direction: float = 0.0) -> bytes:
    """``serialize_message(player_command_to_msg(...))`` with zero padding, fast."""
    return _PC.pack(_CDR_HEADER, int(cycle), int(side), int(unum), int(kind), float(power),
                    float(direction))


def team_commands_to_serialized(cycle: int, side: int, commands: Commands) -> bytes:
    """``serialize_message(team_commands_to_msg(...))`` with zero padding, fast.

    Raises ValueError unless ``commands`` holds exactly 11 entries.
    """
    if len(commands) != N_PER_TEAM:
        raise ValueError(f"a team command holds {N_PER_TEAM} commands, got {len(commands)}")
    cycle = int(cycle)
    side = int(side)
    values: list = [_CDR_HEADER, cycle, side]
    for unum, kind, power, direction in zip(_UNUMS, commands.kind.tolist(),
                                            commands.power.tolist(),
                                            commands.direction.tolist(), strict=True):
        values += (cycle, side, unum, kind, power, direction)
    return _TC.pack(*values)


def clock_to_serialized(cycle: int) -> bytes:
    """A rosgraph_msgs/Clock holding the simulated time of ``cycle``, serialized."""
    return _CLOCK.pack(_CDR_HEADER, *sim_time(cycle))


# --- fast path: serialized commands into raw values (the referee's raw subscriptions) ----
def player_command_from_serialized(data: bytes) -> tuple[int, int, int, int, float, float]:
    """``(cycle, side, unum, kind, power, direction)`` of a serialized PlayerCommand.

    The same values as the fields of ``deserialize_message(data, PlayerCommand)``, not
    validated. Anything but plain little-endian CDR goes through rclpy's deserializer.
    Raises ValueError for data that does not hold a PlayerCommand.
    """
    if data[:2] == _CDR_LE and len(data) >= _PC.size:
        return _PC.unpack_from(data)[1:]
    m = _deserialize(data, PlayerCommand)
    return m.cycle, m.side, m.unum, m.kind, m.power, m.direction


def team_command_from_serialized(data: bytes) -> tuple[int, int, list[tuple]]:
    """``(cycle, side, [(cycle, side, unum, kind, power, direction)] * 11)`` of a
    serialized TeamCommand, as ``deserialize_message(data, TeamCommand)`` has them.

    Not validated. Raises ValueError for data that does not hold a TeamCommand.
    """
    if data[:2] == _CDR_LE and len(data) >= _TC_SIZE:
        _, cycle, side = _TC_HEAD.unpack_from(data)
        return cycle, side, list(_TC_CMD.iter_unpack(
            memoryview(data)[_TC_HEAD.size:_TC_HEAD.size + N_PER_TEAM * _TC_CMD.size]))
    m = _deserialize(data, TeamCommand)
    return m.cycle, m.side, [(c.cycle, c.side, c.unum, c.kind, c.power, c.direction)
                             for c in m.commands]


def _deserialize(data: bytes, msg_type: type):
    from rclpy.serialization import deserialize_message

    try:
        return deserialize_message(data, msg_type)
    except Exception as exc:  # rclpy raises its own error types for undecodable bytes
        raise ValueError(f"not a {msg_type.__name__} ({len(data)} bytes): "
                         f"{' '.join(str(exc).split())[:200]}") from None
