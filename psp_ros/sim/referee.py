"""The referee: play modes, goals, restarts, match clock, score and the global reward.

``Referee.step(commands)`` is the one fixed step sequence of a cycle:
sanitise commands -> who may kick (play mode) -> physics -> rules (goal, out of
play, set pieces, time-outs) -> reward -> the next ``WorldState``.
The same object runs inside the referee node (distributed) and in the headless
runner, so both give the same match for the same seed and commands.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from psp_ros.sim.config import SimConfig
from psp_ros.sim.physics import CommandStats, Physics
from psp_ros.sim.state import (
    N_PER_TEAM,
    N_PLAYERS,
    CommandKind,
    Commands,
    PlayMode,
    Side,
    WorldState,
)

GOALIE = 0  # uniform number 1 of each team, as an index into the team's 11


@dataclass(slots=True)
class MatchStats:
    """Counters of a match, reported in summaries and on /diagnostics."""

    goals: list[tuple[int, Side]] = field(default_factory=list)  # (cycle, scoring side)
    kick_ins: int = 0
    corner_kicks: int = 0
    goal_kicks: int = 0
    drop_balls: int = 0
    commands: CommandStats = field(default_factory=CommandStats)


def derive_streams(seed: int, n: int) -> list[np.random.Generator]:
    """n independent generators from one seed (numpy SeedSequence spawning)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


# A match seed spawns MATCH_STREAMS generators: the physics (the referee's), the home
# (left) team's and the away team's, at these indices, wherever the match is played.
PHYSICS_STREAM, HOME_STREAM, AWAY_STREAM = 0, 1, 2
MATCH_STREAMS = 3


def match_streams(seed: int) -> list[np.random.Generator]:
    """The physics, home and away generators of a match seed, in that order."""
    return derive_streams(seed, MATCH_STREAMS)


def load_kernels(config: SimConfig) -> None:
    """Load (or, after a change to them, compile) the numba kernels of a step now.

    numba prepares a kernel at its first call: about 25 ms each from its cache, about a
    second to compile, some 180 ms or 1.3 s for a whole step. A node calls this while it
    starts, so that the first cycle of its match (timed by the lockstep rate, due in
    100 ms in real time) does not pay for it. It steps a throwaway referee on a stream
    of its own with every player kicking, which reaches every kernel with the argument
    types of a real step; nothing of it is kept.
    """
    kick = Commands.idle(N_PLAYERS)
    kick.kind[:] = CommandKind.KICK
    Referee(config, np.random.default_rng(0)).step(kick)


class Referee:
    """Owns the world and applies the rules. Left is the learning team (reward is its)."""

    def __init__(self, config: SimConfig, rng: np.random.Generator) -> None:
        self.cfg = config
        self.physics = Physics(config, rng)
        self.stats = MatchStats(commands=self.physics.stats)
        pitch = config.pitch
        self._hl, self._hw = pitch.half_length, pitch.half_width
        self._formation = np.array(config.kickoff_formation, dtype=float)
        self._in_area = np.zeros(N_PLAYERS, dtype=bool)
        self.cycle = 0
        self.score = [0, 0]
        self.play_mode = PlayMode.BEFORE_KICK_OFF
        self.mode_cycle = 0
        self.ball_owner = -1
        self.reward = 0.0
        self._spot = np.zeros(2)  # where the ball waits during a set piece
        self._place_for_kick_off(keep_sides=False)

    # --- observation --------------------------------------------------------------
    def state(self) -> WorldState:
        """A snapshot of the current cycle (arrays are copies: safe to keep)."""
        ph = self.physics
        return WorldState(
            cycle=self.cycle, play_mode=self.play_mode, score=(self.score[0], self.score[1]),
            ball_pos=ph.ball_pos.copy(), ball_vel=ph.ball_vel.copy(), pos=ph.pos.copy(),
            vel=ph.vel.copy(), heading=ph.heading.copy(), ball_owner=self.ball_owner,
            reward=self.reward, mode_cycle=self.mode_cycle,
        )

    @property
    def finished(self) -> bool:
        return self.play_mode is PlayMode.TIME_OVER

    # --- the step -----------------------------------------------------------------
    def step(self, commands: Commands) -> WorldState:
        """Advance one cycle with one command per player (22, left team first)."""
        if len(commands) != N_PLAYERS:
            raise ValueError(f"expected {N_PLAYERS} commands, got {len(commands)}")
        self.reward = 0.0
        if self.finished:
            return self.state()
        ph = self.physics
        cmd = ph.sanitise(commands)
        mode = self.play_mode
        self._in_area[:] = False
        self._in_area[GOALIE] = self._in_own_area(ph.pos[GOALIE], Side.LEFT)
        self._in_area[N_PER_TEAM + GOALIE] = self._in_own_area(ph.pos[N_PER_TEAM], Side.RIGHT)
        kicked = ph.apply(cmd, self._may_kick(mode), self._in_area)
        ph.step()
        self.cycle += 1
        if kicked.any():
            self.ball_owner = int(np.flatnonzero(kicked)[-1])
            if mode.is_set_piece:
                self._set_mode(PlayMode.PLAY_ON)
        else:
            self._update_owner()
        self._apply_rules()
        limit = self.cfg.rules.match_cycles
        if limit and self.cycle >= limit:
            self._set_mode(PlayMode.TIME_OVER)
        return self.state()

    def _may_kick(self, mode: PlayMode) -> np.ndarray:
        may = np.zeros(N_PLAYERS, dtype=bool)
        if mode is PlayMode.PLAY_ON:
            may[:] = True
        elif mode.is_set_piece:
            side = mode.restart_side
            may[side * N_PER_TEAM:(side + 1) * N_PER_TEAM] = True
        return may

    def _update_owner(self) -> None:
        """Possession: the nearest player with the ball in kickable reach, else unchanged."""
        ph = self.physics
        d = ph.pos - ph.ball_pos
        d2 = d[:, 0] ** 2 + d[:, 1] ** 2
        i = int(np.argmin(d2))
        if d2[i] <= self.cfg.physics.kickable_distance ** 2:
            self.ball_owner = i

    def _apply_rules(self) -> None:
        ph, mode, rules = self.physics, self.play_mode, self.cfg.rules
        waited = self.cycle - self.mode_cycle
        if mode is PlayMode.PLAY_ON:
            self._check_ball_out()
            if self.cfg.reward.possession_opp_half and 0 <= self.ball_owner < N_PER_TEAM \
                    and ph.ball_pos[0] > 0.0:
                self.reward += self.cfg.reward.possession_opp_half
        elif mode in (PlayMode.GOAL_LEFT, PlayMode.GOAL_RIGHT):
            self._hold_ball()
            if waited >= rules.goal_pause_cycles:
                conceding = Side.RIGHT if mode is PlayMode.GOAL_LEFT else Side.LEFT
                self._place_for_kick_off(keep_sides=True)
                self._set_mode(PlayMode.KICK_OFF_LEFT if conceding is Side.LEFT
                               else PlayMode.KICK_OFF_RIGHT)
        elif mode is PlayMode.BEFORE_KICK_OFF:
            self._hold_ball()
            if waited >= rules.before_kick_off_cycles:
                self._set_mode(PlayMode.KICK_OFF_LEFT)
        elif mode.is_set_piece:
            self._hold_ball()
            self._keep_away(mode.restart_side.opponent, mode)
            if waited >= rules.set_piece_timeout_cycles:
                self.stats.drop_balls += 1
                self._set_mode(PlayMode.PLAY_ON)

    def _check_ball_out(self) -> None:
        ph = self.physics
        x, y = float(ph.ball_pos[0]), float(ph.ball_pos[1])
        r = self.cfg.physics.ball_size
        last = Side.LEFT if self.ball_owner < N_PER_TEAM else Side.RIGHT
        if abs(x) > self._hl + r:
            right_end = x > 0.0
            if abs(y) < self.cfg.pitch.goal_width / 2:
                self._goal(Side.LEFT if right_end else Side.RIGHT)
                return
            defender = Side.RIGHT if right_end else Side.LEFT
            sx = 1.0 if right_end else -1.0
            sy = 1.0 if y > 0.0 else -1.0
            if last is defender:
                inset = self.cfg.rules.corner_inset
                self._set_piece(defender.opponent, "CORNER_KICK",
                                (sx * (self._hl - inset), sy * (self._hw - inset)))
                self.stats.corner_kicks += 1
            else:
                pitch = self.cfg.pitch
                self._set_piece(defender, "GOAL_KICK",
                                (sx * (self._hl - pitch.goal_area_length),
                                 sy * pitch.goal_area_width / 2))
                self.stats.goal_kicks += 1
        elif abs(y) > self._hw + r:
            sy = 1.0 if y > 0.0 else -1.0
            self._set_piece(last.opponent, "KICK_IN", (np.clip(x, -self._hl, self._hl),
                                                        sy * self._hw))
            self.stats.kick_ins += 1

    def _goal(self, scorer: Side) -> None:
        self.score[scorer] += 1
        self.stats.goals.append((self.cycle, scorer))
        rw = self.cfg.reward
        self.reward += rw.goal_for if scorer is Side.LEFT else rw.goal_against
        self._spot = np.array([np.sign(self.physics.ball_pos[0]) * self._hl, 0.0])
        self._set_mode(PlayMode.GOAL_LEFT if scorer is Side.LEFT else PlayMode.GOAL_RIGHT)
        self._hold_ball()

    def _set_piece(self, taker: Side, kind: str, spot: tuple[float, float]) -> None:
        self._spot = np.array(spot, dtype=float)
        mode = PlayMode[f"{kind}_{taker.name}"]
        self._set_mode(mode)
        self._hold_ball()
        self._keep_away(taker.opponent, mode)

    def _set_mode(self, mode: PlayMode) -> None:
        self.play_mode = mode
        self.mode_cycle = self.cycle

    def _hold_ball(self) -> None:
        self.physics.ball_pos[:] = self._spot
        self.physics.ball_vel[:] = 0.0

    def _keep_away(self, side: Side, mode: PlayMode) -> None:
        """Move ``side``'s players out to set_piece_distance from the ball (rcssserver does)."""
        ph = self.physics
        team = slice(side * N_PER_TEAM, (side + 1) * N_PER_TEAM)
        d = ph.pos[team] - self._spot
        dist = np.hypot(d[:, 0], d[:, 1])
        radius = self.cfg.rules.set_piece_distance
        close = dist < radius
        if close.any():
            away = np.where(dist[close, None] > 1e-9, d[close] / np.maximum(dist[close, None],
                                                                           1e-9),
                            np.array([-side.sign, 0.0]))
            ph.pos[team][close] = self._spot + away * (radius + 0.1)
            ph.vel[team][close] = 0.0
        if mode in (PlayMode.KICK_OFF_LEFT, PlayMode.KICK_OFF_RIGHT):
            # At a kick-off every player stays in its own half.
            x = ph.pos[team, 0]
            ph.pos[team, 0] = np.minimum(x, -0.1) if side is Side.LEFT else np.maximum(x, 0.1)
        np.clip(ph.pos[team, 0], -self._hl - 3.0, self._hl + 3.0, out=ph.pos[team, 0])
        np.clip(ph.pos[team, 1], -self._hw - 3.0, self._hw + 3.0, out=ph.pos[team, 1])

    def _in_own_area(self, p: np.ndarray, side: Side) -> bool:
        return self.cfg.pitch.in_penalty_area(p, right=side is Side.RIGHT)

    def _place_for_kick_off(self, keep_sides: bool) -> None:
        """Both teams to the kick-off formation (the right team's rotated by pi).

        At the first kick-off player i takes slot i. After a goal the keeper takes slot
        0 and the field players take the field slots in the order of where they stand
        across the pitch (left to right in their own frame): nobody is teleported to
        the other wing. Slot i is only right for player i if the team's own formation
        is laid out like the kick-off formation; the opponents' shapes are not, and one
        of their midfielders crossed the whole pitch after every goal, so the play was
        thinner on one wing than on the other.
        """
        f = self._formation
        if keep_sides:
            order = np.lexsort((f[1:, 0], f[1:, 1])) + 1  # field slots by (y, then x)
            left, right = self.physics.pos[:N_PER_TEAM], -self.physics.pos[N_PER_TEAM:]
            pos = np.empty((N_PLAYERS, 2))
            for team, own in ((0, left), (N_PER_TEAM, right)):
                players = np.lexsort((own[1:, 0], own[1:, 1])) + 1
                slots = np.empty((N_PER_TEAM, 2))
                slots[0] = f[0]
                slots[players] = f[order]
                pos[team:team + N_PER_TEAM] = slots if team == 0 else -slots
        else:
            pos = np.vstack([f, -f])
        heading = np.r_[np.zeros(N_PER_TEAM), np.full(N_PER_TEAM, np.pi)]
        self._spot = np.zeros(2)
        self.physics.place(pos, heading, self._spot)

    # --- scenarios and tests ----------------------------------------------------------
    def set_situation(self, play_mode: PlayMode, pos: np.ndarray, heading: np.ndarray,
                      ball_pos: np.ndarray, ball_vel: np.ndarray | None = None,
                      vel: np.ndarray | None = None, ball_owner: int = -1) -> None:
        """Put the world in a given situation (rule scenarios, plan tests, replays)."""
        self.physics.place(pos, heading, ball_pos)
        if vel is not None:
            self.physics.vel[:] = vel
        if ball_vel is not None:
            self.physics.ball_vel[:] = ball_vel
        self._spot = np.array(ball_pos, dtype=float)
        self.ball_owner = ball_owner
        self._set_mode(play_mode)
