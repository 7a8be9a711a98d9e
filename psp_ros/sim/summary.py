"""The end-of-match summary and the digest that proves two matches ended identically.

The referee node prints ``summary`` as one JSON line; the equivalence test builds
the same fields from a headless ``Match`` with ``headless_summary`` and compares
them. ``state_digest`` hashes the exact bytes of every float of the final world
(positions, velocities, headings, ball), so equal digests mean bit-for-bit equal
states; ``ball`` repeats the ball position with ``float.hex`` for a human.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from psp_ros.sim.referee import Referee
from psp_ros.sim.state import WorldState


def state_digest(state: WorldState) -> str:
    """SHA-256 over cycle, score, owner and the raw float64 bytes of the world's arrays."""
    h = hashlib.sha256()
    h.update(np.array([state.cycle, state.score[0], state.score[1], state.ball_owner],
                      dtype=np.int64).tobytes())
    for arr in (state.ball_pos, state.ball_vel, state.pos, state.vel, state.heading):
        h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
    return h.hexdigest()


def match_fields(referee: Referee) -> dict[str, Any]:
    """What must agree between a distributed and a headless match of the same seed."""
    st = referee.stats
    state = referee.state()
    return {
        "cycles": referee.cycle,
        "score": [referee.score[0], referee.score[1]],
        "goals": [[c, s.name.lower()] for c, s in st.goals],
        "command_stats": st.commands.as_dict(),
        "restarts": {"kick_ins": st.kick_ins, "corner_kicks": st.corner_kicks,
                     "goal_kicks": st.goal_kicks, "drop_balls": st.drop_balls},
        "state_digest": state_digest(state),
        "ball": [float(v).hex() for v in state.ball_pos],
    }


def headless_summary(match: Any) -> dict[str, Any]:
    """``match_fields`` of a headless ``psp_ros.experiments.match.Match`` after its run."""
    return match_fields(match.referee)


COMPARED_KEYS = ("cycles", "score", "goals", "command_stats", "restarts", "state_digest",
                 "ball")
