"""The end-of-match summary, one record for every way a match is played.

A headless match (``psp-ros match``) and a distributed one (the referee node, read by
``psp-ros launch``) end with the same record: ``match_fields`` of the referee, the
mode and seed, and, from the nodes, the lockstep counters. ``summary_text`` is what a
human reads, ``summary_line`` the machine-readable line of ``--json``, and the full
record (every goal) is what ``summary.json`` holds.

``state_digest`` hashes the exact bytes of every float of the final world
(positions, velocities, headings, ball), so equal digests mean bit-for-bit equal
states: a user compares the digests of a headless and a distributed run of the same
seed to see that they are the same match. ``ball`` repeats the ball position with
``float.hex`` for a human.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from psp_ros.sim.referee import Referee
from psp_ros.sim.state import CYCLES_PER_SECOND, WorldState

SUMMARY_EVENT = "match_summary"
GOALS_SHOWN = 12  # a long match's goals line names the first and last few
DIGEST_SHOWN = 16  # hex digits of the state digest in the human summary

COMPARED_KEYS = ("cycles", "score", "goals", "command_stats", "restarts", "state_digest",
                 "ball")
"""The fields that must agree between a distributed and a headless match of one seed."""


def compared(summary: Mapping[str, Any]) -> dict[str, Any]:
    """The ``COMPARED_KEYS`` of a summary: equal for two runs of the same match."""
    return {k: summary[k] for k in COMPARED_KEYS}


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


def summary_record(referee: Referee, *, mode: str, seed: int,
                   wall_seconds: float | None = None, cycles_played: int | None = None,
                   **extra: Any) -> dict[str, Any]:
    """The whole summary of a match: its fields, how it was played, and ``extra``
    (the referee node's lockstep counters). ``cycles_played`` (default: all of them)
    is what the wall time covers, for the speed."""
    record: dict[str, Any] = {"event": SUMMARY_EVENT, "mode": mode, "seed": seed,
                              "time_over": referee.finished, **match_fields(referee), **extra}
    if wall_seconds is not None:
        played = referee.cycle if cycles_played is None else cycles_played
        record["wall_seconds"] = round(wall_seconds, 3)
        record["cycles_per_second"] = round(played / wall_seconds, 1) if wall_seconds > 0 \
            else 0.0
    return record


def learner_record(decision_index: int, digest: str,
                   theta: Iterable[float] | None = None) -> dict[str, Any]:
    """The learners' part of a summary (``learner``): decision count, digest and, for a
    learning team, theta exact in hex; the same for a headless team and for the agreed
    final status of a launched match's players."""
    record: dict[str, Any] = {"decision_index": int(decision_index), "digest": str(digest)}
    if theta is not None:
        record["theta_hex"] = [float(w).hex() for w in theta]
    return record


def headless_summary(match: Any, wall_seconds: float | None = None) -> dict[str, Any]:
    """The summary of a headless ``psp_ros.experiments.match.Match`` after its run."""
    return summary_record(match.referee, mode="headless", seed=match.seed,
                          wall_seconds=wall_seconds)


def goals_text(goals: list[list[Any]]) -> str:
    """``goals: 354 left, 569 left, ...`` (cycle and scorer); a long list is cut in the
    middle, with the count (every goal is in the full record, summary.json)."""
    named = [f"{c} {side}" for c, side in goals]
    if len(named) > GOALS_SHOWN:
        half = GOALS_SHOWN // 2
        named = [*named[:half], f"... {len(goals) - GOALS_SHOWN} more (summary.json) ...",
                 *named[-half:]]
    return f"goals: {', '.join(named) or 'none'}" + (f" ({len(goals)})" if goals else "")


def _counts(values: Mapping[str, int]) -> str:
    return ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in values.items())


def summary_text(s: Mapping[str, Any], home: str = "left", away: str = "right") -> str:
    """The summary for a human: a few lines, whatever the match's length."""
    cycles = int(s.get("cycles", 0))
    seconds = cycles / CYCLES_PER_SECOND
    score = s.get("score", [0, 0])
    rate = [100.0 * g / seconds if cycles else 0.0 for g in score]
    # A headless match plays the cycles it is asked for; a node match may be stopped.
    stopped = s.get("mode") != "headless" and not s.get("time_over", True)
    lines = [
        f"{home} {score[0]} - {score[1]} {away}   ({seconds:.0f} s simulated, seed "
        f"{s.get('seed')}, {s.get('mode')}{', stopped early' if stopped else ''})",
        f"goals per 100 s: {home} {rate[0]:.2f}, {away} {rate[1]:.2f}",
        goals_text(s.get("goals", [])),
        "restarts: " + _counts(s.get("restarts", {})),
        "commands: " + _counts(s.get("command_stats", {})),
    ]
    if "misses" in s:
        misses = s["misses"]
        dropped = {k: v for k, v in s.get("dropped", {}).items() if v}
        lines.append(
            f"lockstep: misses {misses.get('total', 0)} in {misses.get('cycles', 0)} cycles; "
            f"dropped messages: {_counts(dropped) or 'none'}; answers to republished "
            f"cycles: {s.get('repeats', 0)} (late answers to a cycle the referee sent "
            f"again, not errors)")
    if s.get("foreign_publishers"):
        lines.append("ignored, not of this match: " + "; ".join(
            f"{f['node']} on {f['topic']} ({f['samples']} messages)"
            for f in s["foreign_publishers"]))
    lines.append(f"state digest: {str(s.get('state_digest', ''))[:DIGEST_SHOWN]} "
                 f"(equal digests, the same final state bit for bit; in full with --json)")
    if "cycles_per_second" in s:
        lines.append(f"speed: {s['cycles_per_second']} cycles/s over "
                     f"{s.get('wall_seconds', 0)} s")
    return "\n".join(lines)


def summary_brief(s: Mapping[str, Any]) -> dict[str, Any]:
    """The record without what grows with the match's length (every goal's cycle, the
    opponent's miss gaps): counts stand in for them. The full record is summary.json."""
    brief = {k: v for k, v in s.items() if k != "goals"}
    brief["goal_count"] = len(s.get("goals", []))
    if "misses" in s:
        misses = dict(s["misses"])
        misses["right_gaps"] = len(misses.get("right_gaps", []))
        brief["misses"] = misses
    return brief


def summary_line(s: Mapping[str, Any]) -> str:
    """The ``--json`` line: one JSON object of ``summary_brief``, a few hundred bytes."""
    return json.dumps(summary_brief(s))
