"""Domain types shared by the world, the teams, the planner and the ROS codecs.

Frame and units (the same on every topic of msg_schemas/):
- metres, metres per cycle, radians; one cycle is 100 ms of simulated time;
- origin at the centre spot; +x points to the right-hand goal, the one the
  *left* team (ours, the learning team) attacks; +y points to the left of a
  player who faces +x (counter-clockwise angles, heading 0 faces +x).

Players are stored side by side in fixed-size arrays: index 0..10 are the left
team's uniform numbers 1..11, index 11..21 the right team's 1..11. Use
``player_index(side, unum)`` rather than literal offsets.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

N_PER_TEAM = 11
N_PLAYERS = 2 * N_PER_TEAM
UNUMS = range(1, N_PER_TEAM + 1)  # the uniform numbers of a team: 1..11
CYCLE_SECONDS = 0.1  # simulated time of one cycle, as in rcssserver
CYCLES_PER_SECOND = 10  # 1 / CYCLE_SECONDS, as a whole number
# The longest match a referee plays (its max_cycles), about 3 simulated years.
MAX_CYCLES = 1_000_000_000
_SWAP = np.r_[N_PER_TEAM:N_PLAYERS, 0:N_PER_TEAM]  # the other team first


class Side(enum.IntEnum):
    """The two teams. LEFT starts on the left half and attacks +x."""

    LEFT = 0
    RIGHT = 1

    @property
    def opponent(self) -> Side:
        return Side.RIGHT if self is Side.LEFT else Side.LEFT

    @property
    def sign(self) -> float:
        """+1 for LEFT, -1 for RIGHT: multiply x by it to get the team's own frame."""
        return 1.0 if self is Side.LEFT else -1.0

    @classmethod
    def parse(cls, text: str) -> Side:
        try:
            return cls[text.strip().upper()]
        except KeyError:
            raise ValueError(f"unknown side {text!r}: expected 'left' or 'right'") from None


def player_index(side: Side, unum: int) -> int:
    """Index into the 22-player arrays of ``side``'s uniform number ``unum`` (1..11)."""
    if not 1 <= unum <= N_PER_TEAM:
        raise ValueError(f"uniform number {unum} out of range 1..{N_PER_TEAM}")
    return int(side) * N_PER_TEAM + unum - 1


class PlayMode(enum.IntEnum):
    """Play modes of the referee, after rcssserver's (names kept recognisable)."""

    BEFORE_KICK_OFF = 0
    KICK_OFF_LEFT = 1
    KICK_OFF_RIGHT = 2
    PLAY_ON = 3
    KICK_IN_LEFT = 4
    KICK_IN_RIGHT = 5
    CORNER_KICK_LEFT = 6
    CORNER_KICK_RIGHT = 7
    GOAL_KICK_LEFT = 8
    GOAL_KICK_RIGHT = 9
    GOAL_LEFT = 10
    GOAL_RIGHT = 11
    TIME_OVER = 12

    @property
    def restart_side(self) -> Side | None:
        """The side that takes this set piece (or that scored, for GOAL_*), else None."""
        name = self.name
        if name.endswith("_LEFT"):
            return Side.LEFT
        if name.endswith("_RIGHT"):
            return Side.RIGHT
        return None

    @property
    def is_set_piece(self) -> bool:
        return self.name.startswith(("KICK_OFF", "KICK_IN", "CORNER_KICK", "GOAL_KICK"))

    @classmethod
    def parse(cls, text: str) -> PlayMode:
        try:
            return cls[text.strip().upper()]
        except KeyError:
            valid = ", ".join(m.name.lower() for m in cls)
            raise ValueError(f"unknown play mode {text!r}: expected one of {valid}") from None


class CommandKind(enum.IntEnum):
    """What a player does in one cycle (one command per player per cycle)."""

    NONE = 0
    DASH = 1  # power in [-100, 100]; direction: radians relative to the body
    TURN = 2  # direction: the turn moment, radians, in [-pi, pi]
    KICK = 3  # power in [0, 100]; direction: radians relative to the body

    @classmethod
    def parse(cls, text: str) -> CommandKind:
        try:
            return cls[text.strip().upper()]
        except KeyError:
            valid = ", ".join(m.name.lower() for m in cls)
            raise ValueError(f"unknown command kind {text!r}: expected one of {valid}") from None


@dataclass(slots=True)
class Commands:
    """One cycle of commands for a set of players, as parallel arrays (struct of arrays).

    Teams fill it for their 11 players; the world takes one for all 22. The arrays are
    owned by the object: callers may write into them in place.
    """

    kind: np.ndarray  # int8, CommandKind values
    power: np.ndarray  # float64
    direction: np.ndarray  # float64, radians

    @classmethod
    def idle(cls, n: int = N_PER_TEAM) -> Commands:
        return cls(np.zeros(n, np.int8), np.zeros(n), np.zeros(n))

    def __len__(self) -> int:
        return len(self.kind)

    def set(self, i: int, kind: CommandKind, power: float = 0.0, direction: float = 0.0) -> None:
        self.kind[i] = kind
        self.power[i] = power
        self.direction[i] = direction

    def copy(self) -> Commands:
        return Commands(self.kind.copy(), self.power.copy(), self.direction.copy())


@dataclass(slots=True)
class WorldState:
    """Everything an observer can know about one cycle, in the world frame above.

    ``reward`` is the global reward of the transition that led to this cycle
    (issued by the referee). ``ball_owner`` is the index of the player who last
    touched the ball, or -1.
    """

    cycle: int
    play_mode: PlayMode
    score: tuple[int, int]  # (left, right)
    ball_pos: np.ndarray  # (2,) m
    ball_vel: np.ndarray  # (2,) m/cycle
    pos: np.ndarray  # (22, 2) m
    vel: np.ndarray  # (22, 2) m/cycle
    heading: np.ndarray  # (22,) rad
    ball_owner: int = -1
    reward: float = 0.0
    mode_cycle: int = 0  # cycle at which the current play mode started
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def sim_time(self) -> float:
        """Simulated seconds since kick-off of the match (0.1 s per cycle)."""
        return self.cycle * CYCLE_SECONDS

    def copy(self) -> WorldState:
        return WorldState(
            self.cycle, self.play_mode, self.score, self.ball_pos.copy(), self.ball_vel.copy(),
            self.pos.copy(), self.vel.copy(), self.heading.copy(), self.ball_owner, self.reward,
            self.mode_cycle, dict(self.extra),
        )

    def mirrored(self) -> WorldState:
        """The same state seen by the right team: rotated by pi, teams swapped.

        After mirroring, indices 0..10 are the right team's players, the right team
        attacks +x, and every PlayMode/score is swapped so that "LEFT" means "us".
        Team brains therefore never need to know which side they play on.
        """
        swap = _SWAP
        heading = np.mod(self.heading[swap] + 2.0 * np.pi, 2.0 * np.pi) - np.pi
        owner = -1 if self.ball_owner < 0 else int((self.ball_owner + N_PER_TEAM) % N_PLAYERS)
        return WorldState(
            self.cycle, mirror_play_mode(self.play_mode), (self.score[1], self.score[0]),
            -self.ball_pos, -self.ball_vel, -self.pos[swap], -self.vel[swap], heading,
            owner, self.reward, self.mode_cycle, dict(self.extra),
        )


def _mirror_by_name(mode: PlayMode) -> PlayMode:
    name = mode.name
    if name.endswith("_LEFT"):
        return PlayMode[name[:-5] + "_RIGHT"]
    if name.endswith("_RIGHT"):
        return PlayMode[name[:-6] + "_LEFT"]
    return mode


# The opponent node mirrors every cycle's state: a look-up, not string work each time.
_MIRRORED_MODE = {mode: _mirror_by_name(mode) for mode in PlayMode}


def mirror_play_mode(mode: PlayMode) -> PlayMode:
    """LEFT <-> RIGHT for side-specific play modes; others unchanged."""
    return _MIRRORED_MODE[mode]
