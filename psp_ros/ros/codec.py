"""Conversions between the domain types of ``psp_ros.sim.state`` and psp_ros_msgs.

Both sides use the same frame and units (see ``psp_ros.sim.state``), so the codec
only copies values; it never transforms them and never validates them: receivers
validate (the world rejects or clamps bad commands, teams guard against NaN).

These functions run once per cycle per topic, and in lockstep training far more
often than the 10 Hz of real time, so they are written for speed: numpy arrays
cross as one ``tolist()`` each, and a message can be passed in to be refilled
instead of allocating 22 nested messages per cycle. Message fields are always
given native ``int``/``float`` values, so they also pass rosidl's optional field
checks (``ROS_PYTHON_CHECK_FIELDS=1``).
"""

from __future__ import annotations

import struct
from operator import attrgetter

import numpy as np
from psp_ros_msgs.msg import PlayerCommand, TeamCommand, WorldState

from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, Commands, PlayMode
from psp_ros.sim.state import WorldState as DomainWorldState

CYCLES_PER_SECOND = 10
_NANOSECONDS_PER_CYCLE = 1_000_000_000 // CYCLES_PER_SECOND

# (side, unum) of each player index 0..21: index = side * 11 + unum - 1.
_SIDE_UNUM = tuple((i // N_PER_TEAM, i % N_PER_TEAM + 1) for i in range(N_PLAYERS))
_UNUMS = tuple(range(1, N_PER_TEAM + 1))

_player_values = attrgetter("x", "y", "vx", "vy", "heading")
_command_values = attrgetter("kind", "power", "direction")


def world_state_to_msg(state: DomainWorldState, msg: WorldState | None = None) -> WorldState:
    """Fill ``msg`` (or a new WorldState message) from a domain world state.

    The header stamp is the simulated time of ``state.cycle`` (0.1 s per cycle),
    computed in integers so it is exact. ``state.extra`` has no message field and
    is not carried.
    """
    if msg is None:
        msg = WorldState()
    cycle = int(state.cycle)
    seconds, tenths = divmod(cycle, CYCLES_PER_SECOND)
    stamp = msg.header.stamp
    stamp.sec = seconds
    stamp.nanosec = tenths * _NANOSECONDS_PER_CYCLE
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


def world_state_from_msg(msg: WorldState) -> DomainWorldState:
    """A new domain world state (owning fresh arrays) from a WorldState message.

    Players are taken in array order (index = side * 11 + unum - 1, the message
    contract); their ``side``/``unum`` fields are not consulted. ``sim_time`` and
    the header are not read either: the domain derives them from ``cycle``.
    Raises ValueError for a play mode that is not a PlayMode.
    """
    players = np.array([_player_values(p) for p in msg.players], dtype=np.float64)
    ball = msg.ball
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


def world_state_from_serialized(data: bytes) -> DomainWorldState:
    """A domain world state from a serialized WorldState (a raw subscription's bytes).

    Same result as ``world_state_from_msg(deserialize_message(data, WorldState))``,
    bit for bit, in a fraction of the time. Raises ValueError for a play mode that
    is not a PlayMode or a message too short for its layout.
    """
    if data[:2] != _CDR_LE or len(data) < 16:
        from rclpy.serialization import deserialize_message

        return world_state_from_msg(deserialize_message(data, WorldState))
    buf = memoryview(data)[4:]  # CDR alignment counts from after the encapsulation header
    (frame_len,) = _U32.unpack_from(buf, 8)
    o = _align(12 + frame_len, 4)
    # Everything after frame_id has a fixed layout: check the size before reading it
    # (the same offsets as below), so a short message is a ValueError, not struct.error.
    x0 = _align(_align(_align(o + 5, 4) + 8, 8) + 40 + 2 + 2, 8)
    if len(buf) < x0 + 40 + (N_PLAYERS - 1) * _PLAYER_SIZE + 8:
        raise ValueError(f"serialized WorldState too short ({len(data)} bytes)")
    cycle, play_mode = _U32_U8.unpack_from(buf, o)
    o = _align(o + 5, 4)
    mode_cycle, score_left, score_right = _U32_U16_U16.unpack_from(buf, o)
    o = _align(o + 8, 8)
    head = np.frombuffer(buf, _F8, 5, o)  # sim_time, ball x, y, vx, vy
    o += 40
    (ball_owner,) = _I16.unpack_from(buf, o)
    first = o + 2  # player 0: side, unum, then the floats at the next multiple of 8
    x0 = _align(first + 2, 8)
    rest = x0 + 40  # players 1..21 are 8-aligned: a fixed stride
    end = rest + (N_PLAYERS - 1) * _PLAYER_SIZE
    players = np.empty((N_PLAYERS, 5))
    players[0] = np.frombuffer(buf, _F8, 5, x0)
    players[1:] = np.ndarray((N_PLAYERS - 1, 5), _F8, buf, rest + 8, (_PLAYER_SIZE, 8))
    (reward,) = _F64.unpack_from(buf, end)
    return DomainWorldState(
        cycle=cycle,
        play_mode=PlayMode(play_mode),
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


_U32 = struct.Struct("<I")
_U32_U8 = struct.Struct("<IB")
_U32_U16_U16 = struct.Struct("<IHH")
_I16 = struct.Struct("<h")
_F64 = struct.Struct("<d")
