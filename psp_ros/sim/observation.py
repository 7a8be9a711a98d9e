"""Per-player observations: the referee's state as one player would perceive it.

rcssserver does not report exact distances: a seen object's distance d is quantised
in log space, d' = exp(round(ln(d) / q) * q), so the error grows with distance
(q = 0.1 is about +-5 %), and directions are rounded to whole degrees. We apply the
same model, relative to the observing player, with a small seeded jitter so that two
players at the same distance do not share their error exactly. The referee-announced
part of the state (cycle, play mode, score, ball owner, reward) is never noisy: it is
what every player shares, and what plan decisions are taken from.
"""

from __future__ import annotations

import numpy as np

from psp_ros.sim.config import ObservationNoiseConfig
from psp_ros.sim.state import WorldState


def _quantise_log(d: np.ndarray, q: float) -> np.ndarray:
    return np.exp(np.round(np.log(np.maximum(d, 1e-6)) / q) * q)


def observe(state: WorldState, viewer: int, cfg: ObservationNoiseConfig,
            rng: np.random.Generator) -> WorldState:
    """What player ``viewer`` (0..21) perceives of ``state``; the state itself if noise is off.

    Positions of the ball and of the other players are re-derived from a noisy
    distance and direction as seen from the viewer; the viewer knows its own position,
    velocity and heading exactly (rcssserver's sense_body and localisation, idealised).
    """
    if not cfg.enabled:
        return state
    obs = state.copy()
    me = state.pos[viewer]
    others = np.vstack([state.pos, state.ball_pos[None, :]]) - me  # (23, 2)
    dist = np.hypot(others[:, 0], others[:, 1])
    ang = np.arctan2(others[:, 1], others[:, 0])
    steps = np.full(len(dist), cfg.quantize_step)
    steps[-1] = cfg.ball_quantize_step
    jitter = rng.uniform(-0.5, 0.5, len(dist)) * steps  # where in its bin the truth sits
    noisy_d = _quantise_log(dist, steps) * np.exp(jitter)
    noisy_a = np.round(ang / cfg.angle_step) * cfg.angle_step
    seen = me + np.column_stack([noisy_d * np.cos(noisy_a), noisy_d * np.sin(noisy_a)])
    seen[viewer] = me
    obs.pos[:] = seen[:-1]
    obs.ball_pos[:] = seen[-1]
    return obs
