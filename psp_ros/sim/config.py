"""Typed simulator configuration (rcssserver defaults), loaded from config/sim.yaml.

Units: metres, metres per cycle, radians, cycles (100 ms). Names follow
rcssserver's server.conf where a parameter has a counterpart there, so the
reference value can be looked up (e.g. ``ball_decay`` is ``server::ball_decay``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from psp_ros.config import config_dir, from_mapping, load_yaml, require
from psp_ros.sim.geometry import Pitch


@dataclass(frozen=True, slots=True)
class PhysicsConfig:
    """Bodies, dynamics and the effect of commands."""

    # Ball radius (m).
    ball_size: float = 0.085
    # Ball velocity is multiplied by this every cycle.
    ball_decay: float = 0.94
    # Maximum ball speed (m/cycle).
    ball_speed_max: float = 3.0
    # Maximum ball acceleration one kick can give (m/cycle^2).
    ball_accel_max: float = 2.7
    # Ball movement noise: uniform in +-ball_rand * |v| per axis, every cycle.
    ball_rand: float = 0.05
    # Player body radius (m).
    player_size: float = 0.3
    # Player velocity is multiplied by this every cycle.
    player_decay: float = 0.4
    # Maximum player speed (m/cycle).
    player_speed_max: float = 1.05
    # Maximum player acceleration (m/cycle^2).
    player_accel_max: float = 1.0
    # Player movement noise: uniform in +-player_rand * |v| per axis, every cycle.
    player_rand: float = 0.1
    # Acceleration per unit of dash power (effort 1: stamina is not modelled).
    dash_power_rate: float = 0.006
    # Dash efficiency backwards and sideways (rcssserver v19 back/side_dash_rate).
    back_dash_rate: float = 0.7
    side_dash_rate: float = 0.4
    # A turn of moment m turns the body by m / (1 + inertia_moment * speed).
    inertia_moment: float = 5.0
    # The ball is kickable within player_size + kickable_margin + ball_size of a centre.
    kickable_margin: float = 0.7
    # The goalkeeper in its own penalty area controls the ball within this margin (stands
    # in for rcssserver's catch, catchable_area_l = 1.2).
    goalie_kickable_margin: float = 1.2
    # Ball acceleration per unit of kick power, before direction/distance penalties.
    kick_power_rate: float = 0.027
    # Kick noise: uniform in +-kick_rand * accel per axis.
    kick_rand: float = 0.05
    # Command ranges: dash power in [min_power, max_power], kick power in [0, max_power],
    # turn moment and kick/dash directions in [-max_moment, max_moment] (radians).
    max_power: float = 100.0
    min_power: float = -100.0
    max_moment: float = math.pi
    # Fraction of the speed a ball keeps when it bounces off a post.
    post_restitution: float = 0.5

    def __post_init__(self) -> None:
        for name in ("ball_decay", "player_decay"):
            require(0.0 < getattr(self, name) < 1.0, f"physics.{name} must be in (0, 1)")
        for name in ("ball_size", "player_size", "ball_speed_max", "player_speed_max",
                     "ball_accel_max", "player_accel_max", "dash_power_rate", "kickable_margin",
                     "kick_power_rate", "max_power", "max_moment"):
            require(getattr(self, name) > 0.0, f"physics.{name} must be > 0")
        for name in ("ball_rand", "player_rand", "kick_rand", "inertia_moment"):
            require(getattr(self, name) >= 0.0, f"physics.{name} must be >= 0")
        require(self.min_power < 0.0, "physics.min_power must be < 0")
        require(0.0 <= self.post_restitution <= 1.0, "physics.post_restitution must be in [0, 1]")

    @property
    def kickable_distance(self) -> float:
        """Centre-to-centre distance within which a field player can kick (1.085 m)."""
        return self.player_size + self.kickable_margin + self.ball_size


@dataclass(frozen=True, slots=True)
class RulesConfig:
    """The referee: timings of play modes, set pieces, match length."""

    # Cycles the referee waits in before_kick_off before the first kick-off.
    before_kick_off_cycles: int = 1
    # Cycles of goal_left/goal_right before the kick-off that follows (rcssserver: 50).
    goal_pause_cycles: int = 50
    # If a set piece is not taken within this many cycles, the referee drops the ball
    # (play_on) where it lies (rcssserver drop_ball_time: 100).
    set_piece_timeout_cycles: int = 100
    # Opponents of the taking side are kept this far from the ball at set pieces (m).
    set_piece_distance: float = 9.15
    # Corner kicks are taken this far inside the corner along both lines (m).
    corner_inset: float = 1.0
    # Length of the match (cycles); 0 = no limit (the runner decides when to stop).
    match_cycles: int = 0

    def __post_init__(self) -> None:
        for name in ("before_kick_off_cycles", "goal_pause_cycles", "set_piece_timeout_cycles",
                     "match_cycles"):
            require(getattr(self, name) >= 0, f"rules.{name} must be >= 0")
        require(self.set_piece_distance > 0.0, "rules.set_piece_distance must be > 0")


@dataclass(frozen=True, slots=True)
class RewardConfig:
    """The global reward of a cycle, for the left (learning) team. The paper: goal_for = 1."""

    # Reward when the left team scores.
    goal_for: float = 1.0
    # Reward when the left team concedes (the paper: 0; use a negative value to penalise).
    goal_against: float = 0.0
    # Reward per cycle the left team last touched the ball inside the opponent half.
    possession_opp_half: float = 0.0


@dataclass(frozen=True, slots=True)
class ObservationNoiseConfig:
    """Per-player observation noise, rcssserver-like: distances quantised in log space."""

    # Switch the noise on (the state itself is never noisy; only what players see).
    enabled: bool = False
    # Quantisation step of log(distance) for other players (rcssserver quantize_step).
    quantize_step: float = 0.1
    # The same for the ball (rcssserver quantize_step_l for landmarks is 0.01).
    ball_quantize_step: float = 0.1
    # Angle quantisation (radians); rcssserver reports whole degrees.
    angle_step: float = math.radians(1.0)

    def __post_init__(self) -> None:
        require(self.quantize_step > 0.0, "observation.quantize_step must be > 0")
        require(self.ball_quantize_step > 0.0, "observation.ball_quantize_step must be > 0")
        require(self.angle_step > 0.0, "observation.angle_step must be > 0")


def _default_formation() -> tuple[tuple[float, float], ...]:
    return (
        (-50.0, 0.0), (-36.0, 16.0), (-38.0, 5.0), (-38.0, -5.0), (-36.0, -16.0),
        (-22.0, 20.0), (-24.0, 0.0), (-22.0, -20.0), (-10.0, 12.0), (-2.0, 0.0), (-10.0, -12.0),
    )


@dataclass(frozen=True, slots=True)
class SimConfig:
    """Everything the world and the referee need, in one object."""

    pitch: Pitch = field(default_factory=Pitch)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    rules: RulesConfig = field(default_factory=RulesConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    observation: ObservationNoiseConfig = field(default_factory=ObservationNoiseConfig)
    # Kick-off positions of uniform numbers 1..11 in a team's own frame (own half, x < 0);
    # the referee places both teams there before every kick-off.
    kickoff_formation: tuple[tuple[float, float], ...] = field(default_factory=_default_formation)

    def __post_init__(self) -> None:
        require(len(self.kickoff_formation) == 11, "kickoff_formation must list 11 positions")
        for i, (x, y) in enumerate(self.kickoff_formation):
            require(
                -self.pitch.half_length <= x <= 0.0 and abs(y) <= self.pitch.half_width,
                f"kickoff_formation[{i}] = ({x}, {y}) must lie in the team's own half",
            )


def load_sim_config(source: str | Path | dict[str, Any] | None = None) -> SimConfig:
    """Load a SimConfig from a YAML file, a mapping, or (None) config/sim.yaml."""
    if source is None:
        source = config_dir() / "sim.yaml"
    if isinstance(source, dict):
        return from_mapping(SimConfig, source, "sim")
    return from_mapping(SimConfig, load_yaml(source), str(source))
