"""A PettingZoo ``ParallelEnv`` over the soccer world: one agent per left-team player.

The learning (left) team is split between agents and the non-planning brain; the right
team is a named opponent brain. One ``step`` is one cycle of the referee, exactly as in
:class:`psp_ros.experiments.match.Match`, and ``reset(seed=s)`` spawns the physics,
left-team and right-team streams the way ``Match(..., seed=s)`` does, so a seed names
one episode.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.referee import Referee, match_streams
from psp_ros.sim.state import (
    N_PER_TEAM,
    N_PLAYERS,
    CommandKind,
    Commands,
    PlayMode,
    WorldState,
)
from psp_ros.teams import Team, make_team, team_names

TEAMMATE_BRAIN = "non-planning"

# Observation layout (index ranges of the per-agent vector); see SoccerParallelEnv.
OWN_POS = slice(0, 2)
OWN_VEL = slice(2, 4)
HEADING = slice(4, 6)
BALL_REL = slice(6, 8)
BALL_VEL = slice(8, 10)
TEAMMATES = slice(10, 10 + 2 * (N_PER_TEAM - 1))
OPPONENTS = slice(TEAMMATES.stop, TEAMMATES.stop + 2 * N_PER_TEAM)
PLAY_MODE = slice(OPPONENTS.stop, OPPONENTS.stop + len(PlayMode))
SCORE_DIFF = PLAY_MODE.stop
CYCLE = SCORE_DIFF + 1
OBS_SIZE = CYCLE + 1

# Bounds of the scaled quantities (observations are clipped into them).
POS_LIMIT = 1.2  # positions / (half length, half width): the pitch is [-1, 1]
BALL_REL_LIMIT = 2.0 * POS_LIMIT  # ball minus own position, same scale
VEL_LIMIT = 1.5  # velocities / the configured maximum speed
SCORE_SCALE = 10.0  # (own goals - opponent goals) / SCORE_SCALE, clipped to [-1, 1]


def _observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    high = np.empty(OBS_SIZE, dtype=np.float32)
    high[OWN_POS] = POS_LIMIT
    high[OWN_VEL] = VEL_LIMIT
    high[HEADING] = 1.0
    high[BALL_REL] = BALL_REL_LIMIT
    high[BALL_VEL] = VEL_LIMIT
    high[TEAMMATES] = POS_LIMIT
    high[OPPONENTS] = POS_LIMIT
    high[PLAY_MODE] = 1.0
    high[SCORE_DIFF] = 1.0
    high[CYCLE] = 1.0
    low = -high
    low[PLAY_MODE] = 0.0
    low[CYCLE] = 0.0
    return low, high


class SoccerParallelEnv(ParallelEnv[str, np.ndarray, dict[str, Any]]):
    """The left team's players as PettingZoo agents, against a named opponent brain.

    Agents are ``"left_1" .. "left_<controlled>"``: uniform numbers 1..controlled of the
    left team (``left_1`` is the goalkeeper). The other left players are driven by the
    non-planning brain; the right team by ``opponent`` (a name of ``make_team``).

    **Observation** (per agent, ``Box(shape=(67,), float32)``), in the team's own frame
    (the left team attacks +x, so this is the world frame). Positions are divided by
    (pitch half length, pitch half width), velocities by the configured maximum speed
    (``physics.player_speed_max`` for players, ``ball_speed_max`` for the ball); every
    entry is clipped into the Box bounds (players may wander off the pitch):

    - ``0:2`` own position, in [-1.2, 1.2];
    - ``2:4`` own velocity, in [-1.5, 1.5];
    - ``4:6`` own heading as (cos, sin), in [-1, 1];
    - ``6:8`` ball position minus own position, in [-2.4, 2.4];
    - ``8:10`` ball velocity, in [-1.5, 1.5];
    - ``10:30`` teammates' positions (x, y), by uniform number, self left out, in [-1.2, 1.2];
    - ``30:52`` opponents' positions (x, y), uniform numbers 1..11, in [-1.2, 1.2];
    - ``52:65`` play mode one-hot (index 52 + the ``PlayMode`` value; LEFT = us), in [0, 1];
    - ``65`` (own score - opponent score) / 10, in [-1, 1];
    - ``66`` cycle / max_cycles, in [0, 1].

    The module constants ``OWN_POS`` .. ``CYCLE`` name these ranges.

    **Action** (per agent): ``Dict({"kind": Discrete(4), "power": Box(-100, 100, (1,)),
    "direction": Box(-pi, pi, (1,))})``, float32 boxes (bounds: ``physics.min_power``,
    ``max_power``, ``max_moment``). ``kind`` is a ``CommandKind``
    (0 NONE, 1 DASH, 2 TURN, 3 KICK); ``power`` is the dash/kick power (a kick takes
    [0, 100]) and ``direction`` the dash/kick direction relative to the body or the turn
    moment, radians. Values go to the world as sent: it clamps or rejects out-of-range
    ones and counts them (``Referee.stats.commands``). An agent missing from the actions
    dict does nothing (NONE) this cycle.

    **Reward**: the cycle's global reward (``WorldState.reward``, +1 when the left team
    scores with the default config), the same for every agent. **Terminations** are
    always False (a match has no terminal state); **truncations** are True for all
    agents once ``max_cycles`` cycles have been played (or the referee ends the match,
    ``rules.match_cycles``), after which ``agents`` is empty. **Infos**: per agent
    ``{"cycle": int, "score": (left, right)}``.

    **Seeding**: ``reset(seed=s)`` plays the episode of ``Match(..., seed=s)``'s streams;
    ``reset()`` draws the next episode seed from a generator kept in the env (fresh OS
    entropy at construction, re-seeded by every ``reset(seed=s)``, so
    ``reset(seed=s); reset(); ...`` is reproducible). ``episode_seed`` is the seed of
    the current episode.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "name": "psp_soccer_v0",
        "render_modes": ["rgb_array"],
        "is_parallelizable": True,
    }

    def __init__(self, opponent: str = "opp_a", config: SimConfig | None = None,
                 max_cycles: int = 3000, controlled: int = N_PER_TEAM,
                 render_mode: str | None = None) -> None:
        if opponent not in team_names():
            raise ValueError(f"unknown opponent team {opponent!r}; valid teams: "
                             f"{', '.join(team_names())}")
        if not 1 <= controlled <= N_PER_TEAM:
            raise ValueError(f"controlled must be in 1..{N_PER_TEAM}, got {controlled}")
        if max_cycles < 1:
            raise ValueError(f"max_cycles must be >= 1, got {max_cycles}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}, got {render_mode!r}")
        self.cfg = config if config is not None else load_sim_config()
        self.opponent = opponent
        self.max_cycles = max_cycles
        self.controlled = controlled
        self.render_mode = render_mode
        self.possible_agents = [f"left_{unum}" for unum in range(1, controlled + 1)]
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        low, high = _observation_bounds()
        self._low, self._high = low, high
        self._obs_spaces = {a: spaces.Box(low, high, dtype=np.float32)
                            for a in self.possible_agents}
        self._act_spaces = {a: self._make_action_space() for a in self.possible_agents}
        pitch, phys = self.cfg.pitch, self.cfg.physics
        self._pos_scale = np.array([pitch.half_length, pitch.half_width])
        self._player_vmax = phys.player_speed_max
        self._ball_vmax = phys.ball_speed_max
        # Row k: the left-team indices of agent k's teammates, by uniform number.
        idx = np.arange(N_PER_TEAM)
        self._mates = np.array([np.delete(idx, k) for k in range(controlled)])
        self._seeds = np.random.default_rng(np.random.SeedSequence())
        self.episode_seed: int | None = None
        self._referee: Referee | None = None
        self._state: WorldState | None = None
        self._left_brain: Team | None = None
        self._right_brain: Team | None = None
        self._cmd = Commands.idle(N_PLAYERS)

    def _make_action_space(self) -> spaces.Dict:
        p = self.cfg.physics
        return spaces.Dict({
            "kind": spaces.Discrete(len(CommandKind)),
            "power": spaces.Box(p.min_power, p.max_power, (1,), dtype=np.float32),
            "direction": spaces.Box(-p.max_moment, p.max_moment, (1,), dtype=np.float32),
        })

    def observation_space(self, agent: str) -> spaces.Box:
        """The (same, per-agent) observation Box of ``agent``; layout in the class doc."""
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Dict:
        """The (same, per-agent) action Dict of ``agent``; seed it for reproducible samples."""
        return self._act_spaces[agent]

    # --- episode ----------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode at the first kick-off; ``options`` is accepted and unused."""
        if seed is not None:
            # The fourth child of the match seed: independent of its three streams.
            self._seeds = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(3,)))
            self.episode_seed = int(seed)
        else:
            self.episode_seed = int(self._seeds.integers(2**63))
        physics_rng, left_rng, right_rng = match_streams(self.episode_seed)
        self._referee = Referee(self.cfg, physics_rng)
        self._left_brain = (make_team(TEAMMATE_BRAIN, self.cfg, left_rng)
                            if self.controlled < N_PER_TEAM else None)
        self._right_brain = make_team(self.opponent, self.cfg, right_rng)
        self._state = self._referee.state()
        self.agents = list(self.possible_agents)
        return self._observe(self._state), self._infos(self._state)

    def step(self, actions: dict[str, dict[str, Any]]) -> tuple[
        dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Play one cycle with the agents' actions; returns PettingZoo's five dicts."""
        if self._state is None or not self.agents:
            raise RuntimeError("the episode is over (or never started): call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions for unknown or finished agents: {sorted(unknown)}")
        state, cmd = self._state, self._cmd
        _put(cmd, self._right_brain.act(state.mirrored()), N_PER_TEAM)
        if self._left_brain is not None:
            _put(cmd, self._left_brain.act(state), 0)
        for agent in self.agents:
            i = self._index[agent]
            action = actions.get(agent)
            if action is None:
                cmd.set(i, CommandKind.NONE)
            else:
                kind, power, direction = _action_values(agent, action)
                cmd.kind[i] = kind if -128 <= kind < 128 else -1  # the world rejects both
                cmd.power[i] = power
                cmd.direction[i] = direction
        state = self._state = self._referee.step(cmd)
        agents = self.agents
        done = state.cycle >= self.max_cycles or self._referee.finished
        observations = self._observe(state)
        rewards = dict.fromkeys(agents, float(state.reward))
        terminations = dict.fromkeys(agents, False)
        truncations = dict.fromkeys(agents, done)
        infos = self._infos(state)
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    # --- observations -----------------------------------------------------------------
    def _observe(self, s: WorldState) -> dict[str, np.ndarray]:
        own = np.array([self._index[a] for a in self.agents], dtype=int)
        pos = s.pos / self._pos_scale
        obs = np.empty((len(own), OBS_SIZE), dtype=np.float64)
        obs[:, OWN_POS] = pos[own]
        obs[:, OWN_VEL] = s.vel[own] / self._player_vmax
        obs[:, HEADING.start] = np.cos(s.heading[own])
        obs[:, HEADING.start + 1] = np.sin(s.heading[own])
        obs[:, BALL_REL] = (s.ball_pos - s.pos[own]) / self._pos_scale
        obs[:, BALL_VEL] = s.ball_vel / self._ball_vmax
        obs[:, TEAMMATES] = pos[self._mates[own]].reshape(len(own), -1)
        obs[:, OPPONENTS] = pos[N_PER_TEAM:].reshape(-1)
        obs[:, PLAY_MODE] = 0.0
        obs[:, PLAY_MODE.start + int(s.play_mode)] = 1.0
        obs[:, SCORE_DIFF] = (s.score[0] - s.score[1]) / SCORE_SCALE
        obs[:, CYCLE] = s.cycle / self.max_cycles
        out = np.clip(obs.astype(np.float32), self._low, self._high)
        return {agent: out[k] for k, agent in enumerate(self.agents)}

    def _infos(self, s: WorldState) -> dict[str, dict[str, Any]]:
        return {agent: {"cycle": s.cycle, "score": s.score} for agent in self.agents}

    # --- rendering --------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """An (H, W, 3) uint8 picture of the current cycle for "rgb_array", else None."""
        if self.render_mode is None:
            return None
        if self._state is None:
            raise RuntimeError("nothing to render before reset()")
        # matplotlib is only imported when a picture is asked for.
        from matplotlib import image

        from psp_ros.sim.render import render_png

        with tempfile.TemporaryDirectory() as tmp:
            path = render_png(self._state, Path(tmp) / "frame.png", self.cfg.pitch,
                              home="agents", away=self.opponent)
            rgba = image.imread(path)
        return (rgba[..., :3] * 255.0).round().astype(np.uint8)

    def close(self) -> None:
        """Nothing to release (the world holds no external resources)."""


def _put(cmd: Commands, team: Commands, offset: int) -> None:
    """Copy a team's 11 commands into rows offset..offset+10 of the 22-player commands."""
    rows = slice(offset, offset + N_PER_TEAM)
    cmd.kind[rows] = team.kind
    cmd.power[rows] = team.power
    cmd.direction[rows] = team.direction


def _action_values(agent: str, action: Any) -> tuple[int, float, float]:
    """``(kind, power, direction)`` of one agent's action dict, as sent; ValueError,
    naming the agent and what is missing, for anything that is not such a dict."""
    try:
        return (int(action["kind"]), float(np.asarray(action["power"]).item()),
                float(np.asarray(action["direction"]).item()))
    except KeyError as exc:
        raise ValueError(f"action of {agent}: no {exc.args[0]!r} (an action is a dict with "
                         f"kind, power and direction)") from None
    except (TypeError, ValueError, IndexError) as exc:
        raise ValueError(f"action of {agent}: expected a dict with an integer kind and "
                         f"one number each for power and direction ({exc})") from None
