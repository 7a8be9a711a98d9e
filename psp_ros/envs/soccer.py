"""A PettingZoo ``ParallelEnv`` over the soccer world: one agent per left-team player.

The learning (left) team is split between agents and the non-planning brain; the right
team is a named opponent brain. One ``step`` is one cycle of the referee, exactly as in
:class:`psp_ros.experiments.match.Match`, and ``reset(seed=s)`` spawns the physics,
left-team and right-team streams the way ``Match(..., seed=s)`` does, so a seed names
one episode.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from psp_ros.sim.config import PhysicsConfig, SimConfig, load_sim_config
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

# Action forms (the ``action_type`` argument); see SoccerParallelEnv.
ACTION_TYPES = ("dict", "discrete", "box")
# The discrete grid: powers as fractions of physics.max_power (dash and kick), directions
# (dash/kick direction relative to the body, turn moment) as fractions of
# physics.max_moment: with the default config 30/60/100 and the 8 compass directions.
POWER_LEVELS = (0.3, 0.6, 1.0)
DIRECTION_LEVELS = (-0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0)
N_DISCRETE = 1 + 2 * len(POWER_LEVELS) * len(DIRECTION_LEVELS) + len(DIRECTION_LEVELS)
# The Box form: one score per kind (the highest wins), then power, then direction.
BOX_KIND = slice(0, len(CommandKind))
BOX_POWER = len(CommandKind)
BOX_DIRECTION = BOX_POWER + 1
BOX_SIZE = BOX_DIRECTION + 1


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


def discrete_actions(physics: PhysicsConfig) -> np.ndarray:
    """The ``(N_DISCRETE, 3)`` table of the discrete action form: row ``a`` is the
    ``(kind, power, direction)`` that action ``a`` sends (layout in SoccerParallelEnv)."""
    rows: list[tuple[float, float, float]] = [(CommandKind.NONE, 0.0, 0.0)]
    for kind in (CommandKind.DASH, CommandKind.TURN, CommandKind.KICK):
        powers = (0.0,) if kind is CommandKind.TURN else POWER_LEVELS
        rows += [(kind, p * physics.max_power, d * physics.max_moment)
                 for p in powers for d in DIRECTION_LEVELS]
    table = np.array(rows, dtype=np.float64)
    assert len(table) == N_DISCRETE
    return table


def box_commands(box: np.ndarray, physics: PhysicsConfig
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(kind, power, direction)`` arrays of ``(n, BOX_SIZE)`` Box actions, by the rule of
    SoccerParallelEnv's docstring: the kind is the argmax of the four scores (the lowest
    on a tie); power and direction are mapped from [-1, 1] linearly (kick power onto
    [0, max_power]) and not clipped; NONE sends zeros, TURN no power."""
    p = physics
    box = np.asarray(box, dtype=np.float64)
    kind = np.argmax(box[:, BOX_KIND], axis=1)
    x = box[:, BOX_POWER]
    dash = p.min_power + 0.5 * (x + 1.0) * (p.max_power - p.min_power)
    kick = 0.5 * (x + 1.0) * p.max_power
    power = np.where(kind == CommandKind.KICK, kick,
                     np.where(kind == CommandKind.DASH, dash, 0.0))
    direction = np.where(kind == CommandKind.NONE, 0.0, box[:, BOX_DIRECTION] * p.max_moment)
    return kind, power, direction


class UniformBox(spaces.Box):
    """A bounded float ``Box`` whose ``sample`` skips gymnasium's per-call case analysis.

    It draws the same numbers as ``Box.sample`` from the same generator state, several
    times faster: sampling eleven agents' actions was most of a sampled step's time.
    """

    def __init__(self, low: float | np.ndarray, high: float | np.ndarray,
                 shape: tuple[int, ...] | None = None, dtype: Any = np.float32) -> None:
        super().__init__(low, high, shape, dtype=dtype)
        if not (self.is_bounded("both") and self.dtype.kind == "f"):
            raise ValueError("UniformBox is for bounded float boxes")
        # Box.sample calls Generator.uniform(low, high) with the float64 values of the
        # bounds, which computes low + (high - low) * random(): the same doubles, without
        # uniform's argument checks (numpy array reductions, most of its time).
        self._sample_low = self.low.astype(np.float64)
        self._sample_range = self.high.astype(np.float64) - self._sample_low

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None:
            return super().sample(mask, probability)  # gymnasium's error
        u = self.np_random.random(self.shape)
        return (self._sample_low + self._sample_range * u).astype(self.dtype)


class SoccerParallelEnv(ParallelEnv[str, np.ndarray, Any]):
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

    **Action** (per agent), in the form ``action_type`` names. Every form ends as one
    command ``(kind, power, direction)``: ``kind`` a ``CommandKind`` (0 NONE, 1 DASH,
    2 TURN, 3 KICK), ``power`` the dash power (in [``physics.min_power``, ``max_power``],
    default [-100, 100]) or kick power (in [0, ``max_power``]), ``direction`` the
    dash/kick direction relative to the body or the turn moment, radians (in
    [-``max_moment``, ``max_moment``], default [-pi, pi]).

    - ``"dict"`` (default): ``Dict({"kind": Discrete(4), "power": Box(-100, 100, (1,)),
      "direction": Box(-pi, pi, (1,))})``, float32 boxes with the physics bounds, sent as
      they are. Do not flatten it with ``gymnasium.spaces.utils.flatten_space``: that
      orders the keys alphabetically and reads a kind one-hot back with ``argmax`` of
      nothing in particular; use ``"box"``.
    - ``"discrete"``: ``Discrete(57)``, the grid kind x power x direction, in this order
      (``discrete_actions(cfg.physics)`` is the table, one row per action): ``0`` NONE;
      ``1 + 8 p + d`` DASH; ``25 + d`` TURN; ``33 + 8 p + d`` KICK, for power level
      ``p`` in 0..2 (``POWER_LEVELS``: 0.3, 0.6, 1.0 x ``max_power``: 30, 60, 100) and
      direction ``d`` in 0..7 (``DIRECTION_LEVELS``: -0.75, -0.5, ..., 0.75, 1.0 x
      ``max_moment``: -3pi/4 .. pi in steps of pi/4, ``d = 3`` straight ahead).
    - ``"box"``: ``Box(-1, 1, (6,), float32)``: ``0:4`` one score per kind (NONE, DASH,
      TURN, KICK): the kind is the ``argmax``, the lowest kind on a tie, so any real
      scores choose a kind; ``4`` power: DASH ``min_power + (x + 1) / 2 (max_power -
      min_power)`` (default ``100 x``), KICK ``(x + 1) / 2 max_power``; ``5`` direction
      ``x max_moment``. Power and direction beyond [-1, 1] map beyond the world's ranges,
      where the world clips them to its bounds and counts them.

    ``idle_action()`` is NONE in the env's form. **Bad input**: every live agent needs an
    action each step, and each must be of its space's shape: a missing or unknown agent,
    a kind or index outside its ``Discrete``, a NaN or inf, or a malformed action raises
    ``ValueError`` naming the agent. A power or direction out of range is clipped by the
    world and counted (``command_stats["clamped"]``), as the referee does for any team.

    **Reward**: the cycle's global reward (``WorldState.reward``, +1 when the left team
    scores with the default config), the same for every agent. **Terminations** are
    always False (a match has no terminal state); **truncations** are True for all
    agents once ``max_cycles`` cycles have been played (or the referee ends the match,
    ``rules.match_cycles``), after which ``agents`` is empty. **Infos**: per agent
    ``{"cycle": int, "score": (left, right)}``.

    **Seeding**: ``reset(seed=s)`` plays the episode of ``Match(..., seed=s)``'s streams;
    ``reset()`` draws the next episode seed from a generator kept in the env (fresh OS
    entropy at construction, re-seeded by every ``reset(seed=s)``, so
    ``reset(seed=s); reset(); ...`` is reproducible). A copy (pickle, cloudpickle,
    ``copy.deepcopy``, as vector envs make them) of an env that was never given a seed
    takes fresh OS entropy for its generator, so copies play different episodes; a copy
    of a seeded env continues its sequence. ``episode_seed`` is the seed of the current
    episode.

    **Rendering**: ``render_mode="rgb_array"``: ``render()`` returns an (H, W, 3) uint8
    picture. ``"human"`` (PettingZoo's convention): ``reset`` and ``step`` draw the
    current cycle in a matplotlib window and ``render()`` returns None. Without a display
    (no ``DISPLAY``/``WAYLAND_DISPLAY`` on Linux) or a GUI toolkit for matplotlib it
    warns once, in one line, and draws nothing.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "name": "psp_soccer_v0",
        "render_modes": ["human", "rgb_array"],
        "is_parallelizable": True,
    }

    def __init__(self, opponent: str = "opp_a", config: SimConfig | None = None,
                 max_cycles: int = 3000, controlled: int = N_PER_TEAM,
                 render_mode: str | None = None, action_type: str = "dict") -> None:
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
        if action_type not in ACTION_TYPES:
            raise ValueError(f"action_type must be one of {', '.join(ACTION_TYPES)}, "
                             f"got {action_type!r}")
        self.cfg = config if config is not None else load_sim_config()
        self.opponent = opponent
        self.max_cycles = max_cycles
        self.controlled = controlled
        self.render_mode = render_mode
        self.action_type = action_type
        self.possible_agents = [f"left_{unum}" for unum in range(1, controlled + 1)]
        self.agents: list[str] = []
        self._agent_set = frozenset(self.possible_agents)
        low, high = _observation_bounds()
        self._low, self._high = low, high
        self._obs_spaces = {a: spaces.Box(low, high, dtype=np.float32)
                            for a in self.possible_agents}
        self._act_spaces = {a: self._make_action_space() for a in self.possible_agents}
        pitch, phys = self.cfg.pitch, self.cfg.physics
        self._inv_scale = 1.0 / np.array([pitch.half_length, pitch.half_width])
        self._inv_player_vmax = 1.0 / phys.player_speed_max
        self._inv_ball_vmax = 1.0 / phys.ball_speed_max
        self._table = discrete_actions(phys)
        # Row k: the left-team indices of agent k's teammates, by uniform number.
        idx = np.arange(N_PER_TEAM)
        self._mates = np.array([np.delete(idx, k) for k in range(controlled)])
        self._seeds = np.random.default_rng(np.random.SeedSequence())
        self._seeded = False  # whether _seeds comes from a reset(seed=...)
        self.episode_seed: int | None = None
        self._referee: Referee | None = None
        self._state: WorldState | None = None
        self._left_brain: Team | None = None
        self._right_brain: Team | None = None
        self._cmd = Commands.idle(N_PLAYERS)
        self._window: _Window | None = None

    def _make_action_space(self) -> spaces.Space:
        p = self.cfg.physics
        if self.action_type == "discrete":
            return spaces.Discrete(N_DISCRETE)
        if self.action_type == "box":
            return UniformBox(-1.0, 1.0, (BOX_SIZE,), dtype=np.float32)
        return spaces.Dict({
            "kind": spaces.Discrete(len(CommandKind)),
            "power": UniformBox(p.min_power, p.max_power, (1,), dtype=np.float32),
            "direction": UniformBox(-p.max_moment, p.max_moment, (1,), dtype=np.float32),
        })

    def observation_space(self, agent: str) -> spaces.Box:
        """The (same, per-agent) observation Box of ``agent``; layout in the class doc."""
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        """The (same, per-agent) action space of ``agent`` (of the form ``action_type``);
        seed it for reproducible samples."""
        return self._act_spaces[agent]

    def idle_action(self) -> Any:
        """The NONE command in this env's action form (what an agent sends to do nothing)."""
        if self.action_type == "discrete":
            return 0
        if self.action_type == "box":
            return np.array([1, -1, -1, -1, 0, 0], dtype=np.float32)
        return {"kind": 0, "power": np.zeros(1, np.float32),
                "direction": np.zeros(1, np.float32)}

    @property
    def command_stats(self) -> dict[str, int]:
        """The episode's counts of commands the world did not take as sent (all players):
        ``rejected``, ``clamped`` (clipped into range), ``kicks_out_of_reach``."""
        if self._referee is None:
            raise RuntimeError("no episode yet: call reset()")
        return self._referee.stats.commands.as_dict()

    # --- copies -----------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_window"] = None  # a window stays with the process that opened it
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if not self._seeded:
            # A copy of an unseeded env must not replay its original's episode seeds.
            self._seeds = np.random.default_rng(np.random.SeedSequence())

    # --- episode ----------------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """Start an episode at the first kick-off; ``options`` is accepted and unused."""
        if seed is not None:
            # The fourth child of the match seed: independent of its three streams.
            self._seeds = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(3,)))
            self._seeded = True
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
        if self.render_mode == "human":
            self.render()
        return self._observe(self._state), self._infos(self._state)

    def step(self, actions: dict[str, Any]) -> tuple[
        dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Play one cycle with the agents' actions; returns PettingZoo's five dicts."""
        if self._state is None or not self.agents:
            raise RuntimeError("the episode is over (or never started): call reset()")
        if actions.keys() != self._agent_set:
            self._key_error(actions)
        state, cmd = self._state, self._cmd
        _put(cmd, self._right_brain.act(state.mirrored()), N_PER_TEAM)
        if self._left_brain is not None:
            _put(cmd, self._left_brain.act(state), 0)
        self._commands(actions, cmd)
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
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    # --- actions ----------------------------------------------------------------------
    def _key_error(self, actions: dict[str, Any]) -> None:
        unknown = sorted(set(actions) - self._agent_set, key=str)
        if unknown:
            raise ValueError(f"actions for unknown or finished agents: {unknown}")
        missing = [a for a in self.agents if a not in actions]
        raise ValueError(f"no action for {', '.join(missing)}: every live agent "
                         f"(env.agents) needs one each step; env.idle_action() does nothing")

    def _commands(self, actions: dict[str, Any], cmd: Commands) -> None:
        """Write the agents' commands into rows 0..controlled-1 of ``cmd``."""
        n, agents = self.controlled, self.agents
        if self.action_type == "dict":
            for i, agent in enumerate(agents):
                cmd.kind[i], cmd.power[i], cmd.direction[i] = _dict_command(agent,
                                                                           actions[agent])
            return
        values = [actions[a] for a in agents]
        if self.action_type == "discrete":
            try:
                index = np.asarray(values)
            except ValueError:  # actions of several shapes
                index = np.zeros(0)
            if index.shape != (n,) or index.dtype.kind not in "iu" or (
                    (index < 0) | (index >= N_DISCRETE)).any():
                for agent, value in zip(agents, values, strict=True):
                    _check_discrete(agent, value)
                index = np.array([int(v) for v in values])  # e.g. uint64 and int64 mixed
            row = self._table[index]
            cmd.kind[:n] = row[:, 0]
            cmd.power[:n] = row[:, 1]
            cmd.direction[:n] = row[:, 2]
            return
        try:
            box = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            box = None
        if box is None or box.shape != (n, BOX_SIZE) or not np.isfinite(box).all():
            for agent, value in zip(agents, values, strict=True):
                _check_box(agent, value)
        cmd.kind[:n], cmd.power[:n], cmd.direction[:n] = box_commands(box, self.cfg.physics)

    # --- observations -----------------------------------------------------------------
    def _observe(self, s: WorldState) -> dict[str, np.ndarray]:
        # Agents are always all or none of possible_agents: agent k is left-team row k.
        n = len(self.agents)
        pos = s.pos * self._inv_scale
        own = s.pos[:n]
        obs = np.empty((n, OBS_SIZE), dtype=np.float32)
        obs[:, OWN_POS] = pos[:n]
        obs[:, OWN_VEL] = s.vel[:n] * self._inv_player_vmax
        obs[:, HEADING.start] = np.cos(s.heading[:n])
        obs[:, HEADING.start + 1] = np.sin(s.heading[:n])
        obs[:, BALL_REL] = (s.ball_pos - own) * self._inv_scale
        obs[:, BALL_VEL] = s.ball_vel * self._inv_ball_vmax
        obs[:, TEAMMATES] = pos[self._mates[:n]].reshape(n, -1)
        obs[:, OPPONENTS] = pos[N_PER_TEAM:].reshape(-1)
        obs[:, PLAY_MODE] = 0.0
        obs[:, PLAY_MODE.start + int(s.play_mode)] = 1.0
        obs[:, SCORE_DIFF] = (s.score[0] - s.score[1]) / SCORE_SCALE
        obs[:, CYCLE] = s.cycle / self.max_cycles
        np.clip(obs, self._low, self._high, out=obs)
        return dict(zip(self.agents, obs, strict=True))

    def _infos(self, s: WorldState) -> dict[str, dict[str, Any]]:
        return {agent: {"cycle": s.cycle, "score": s.score} for agent in self.agents}

    # --- rendering --------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """For "rgb_array" an (H, W, 3) uint8 picture of the current cycle; for "human"
        the picture in a window (None); None without a render mode."""
        if self.render_mode is None:
            return None
        if self._state is None:
            raise RuntimeError("nothing to render before reset()")
        if self.render_mode == "rgb_array":
            return self._frame()
        if self._window is None:
            self._window = _Window()
        if self._window.usable:
            self._window.show(self._frame())
        return None

    def _frame(self) -> np.ndarray:
        # matplotlib is only imported when a picture is asked for.
        from matplotlib import image

        from psp_ros.sim.render import render_png

        with tempfile.TemporaryDirectory() as tmp:
            path = render_png(self._state, Path(tmp) / "frame.png", self.cfg.pitch,
                              home="agents", away=self.opponent)
            rgba = image.imread(path)
        return (rgba[..., :3] * 255.0).round().astype(np.uint8)

    def close(self) -> None:
        """Close the "human" window, if one is open (the world holds no other resources)."""
        if self._window is not None:
            self._window.close()
            self._window = None


# GUI backends of matplotlib tried for a "human" window, in this order.
GUI_BACKENDS = ("MacOSX", "QtAgg", "TkAgg", "GTK4Agg", "GTK3Agg", "WXAgg")


def display_available() -> bool:
    """Whether a window can be shown: always on macOS and Windows, on other systems when
    ``DISPLAY`` or ``WAYLAND_DISPLAY`` is set."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def gui_backend() -> str | None:
    """Switch pyplot to the first GUI backend of ``GUI_BACKENDS`` that loads; its name,
    or None when none does."""
    import matplotlib.pyplot as plt

    for name in GUI_BACKENDS:
        try:
            plt.switch_backend(name)
        except (ImportError, RuntimeError, ValueError):
            continue
        return name
    return None


class _Window:
    """A matplotlib window showing the newest frame ("human" rendering)."""

    def __init__(self) -> None:
        self._fig: Any = None
        self._image: Any = None
        reason = None
        if not display_available():
            reason = "no display (DISPLAY and WAYLAND_DISPLAY are unset)"
        elif gui_backend() is None:
            reason = (f"no GUI backend of matplotlib loads (tried {', '.join(GUI_BACKENDS)}; "
                      f"install tkinter or PyQt)")
        self.usable = reason is None
        if reason is not None:
            warnings.warn(f"render_mode='human' draws nothing: {reason}; "
                          f"render_mode='rgb_array' gives the frames", stacklevel=4)

    def show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._fig is None or not plt.fignum_exists(self._fig.number):
            self._fig, ax = plt.subplots(figsize=(frame.shape[1] / 100, frame.shape[0] / 100))
            ax.axis("off")
            self._fig.subplots_adjust(0, 0, 1, 1)
            self._image = ax.imshow(frame)
            plt.show(block=False)
        else:
            self._image.set_data(frame)
        self._fig.canvas.draw_idle()
        self._fig.canvas.flush_events()

    @property
    def frame(self) -> np.ndarray | None:
        """The frame the window shows (None before the first)."""
        return None if self._image is None else np.asarray(self._image.get_array())

    def close(self) -> None:
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = self._image = None


def _put(cmd: Commands, team: Commands, offset: int) -> None:
    """Copy a team's 11 commands into rows offset..offset+10 of the 22-player commands."""
    rows = slice(offset, offset + N_PER_TEAM)
    cmd.kind[rows] = team.kind
    cmd.power[rows] = team.power
    cmd.direction[rows] = team.direction


def _dict_command(agent: str, action: Any) -> tuple[int, float, float]:
    """``(kind, power, direction)`` of one agent's action dict, as sent; ValueError,
    naming the agent and what is wrong, for anything that is not such a dict."""
    try:
        kind = action["kind"]
        power = float(np.asarray(action["power"]).item())
        direction = float(np.asarray(action["direction"]).item())
        if isinstance(kind, (bool, np.bool_)) or int(kind) != kind:
            raise TypeError(f"kind {kind!r} is not an integer")
        kind = int(kind)
    except KeyError as exc:
        raise ValueError(f"action of {agent}: no {exc.args[0]!r} (an action is a dict with "
                         f"kind, power and direction)") from None
    except (TypeError, ValueError, IndexError) as exc:
        raise ValueError(f"action of {agent}: expected a dict with an integer kind and "
                         f"one number each for power and direction ({exc})") from None
    if not 0 <= kind < len(CommandKind):
        raise ValueError(f"action of {agent}: kind {kind} is outside Discrete(4) "
                         f"(0 NONE, 1 DASH, 2 TURN, 3 KICK)")
    if not (math.isfinite(power) and math.isfinite(direction)):
        raise ValueError(f"action of {agent}: power {power} and direction {direction} "
                         f"must be finite numbers")
    return kind, power, direction


def _check_discrete(agent: str, value: Any) -> None:
    """ValueError naming ``agent`` unless ``value`` is an action index of the grid."""
    arr = np.asarray(value)
    if arr.shape != () or arr.dtype.kind not in "iu":
        raise ValueError(f"action of {agent}: expected one integer in 0..{N_DISCRETE - 1} "
                         f"(Discrete({N_DISCRETE})), got {value!r}")
    if not 0 <= int(arr) < N_DISCRETE:
        raise ValueError(f"action of {agent}: {int(arr)} is outside Discrete({N_DISCRETE}) "
                         f"(0..{N_DISCRETE - 1})")


def _check_box(agent: str, value: Any) -> None:
    """ValueError naming ``agent`` unless ``value`` is a finite vector of the Box's shape."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (BOX_SIZE,):
        shape = "no numbers" if arr is None else f"shape {arr.shape}"
        raise ValueError(f"action of {agent}: expected {BOX_SIZE} numbers (kind scores "
                         f"NONE, DASH, TURN, KICK, power, direction), got {shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"action of {agent}: NaN or inf in {arr.tolist()}")
