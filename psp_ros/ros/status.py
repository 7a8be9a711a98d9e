"""Do the 11 learners agree? PlanStatus bookkeeping shared by the launcher and ``team status``.

Each player node runs its own copy of the PSP learner; they stay identical because they
see the same states and draw from the same seeded stream, never by talking. PlanStatus
(one per decision, per player) is how an observer checks that: at the same decision
index every player must report the same learner digest.

``StatusBoard`` keeps the last few statuses of each player by decision index, so a
consistent snapshot can be taken even while the 11 messages of one decision are still
arriving: the latest decision index that every player has reported. ``Agreement`` is
the verdict on such a snapshot, with the one-line text the tools print.

At TIME_OVER every player node also writes its final status to
``final_status_player_N.json`` (``final_status_record``: theta as ``float.hex`` too),
which is what the launcher's end-of-match check and the equivalence test compare.
"""

from __future__ import annotations

import json
from collections import Counter, OrderedDict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ALL_UNUMS = tuple(range(1, 12))
DIGEST_SHORT = 12
_HISTORY = 64  # decisions kept per player


def short(digest: str) -> str:
    return digest[:DIGEST_SHORT]


def theta_text(theta: Iterable[float], digits: int = 4) -> str:
    return "[" + ", ".join(f"{float(w):+.{digits}f}" for w in theta) + "]"


def status_from_msg(msg: Any) -> dict[str, Any]:
    """A PlanStatus message as the dict ``PlanningTeam.status()`` returns (plus unum)."""
    return {
        "unum": int(msg.unum),
        "decision_index": int(msg.decision_index),
        "plan_id": int(msg.plan_id),
        "plan_name": str(msg.plan_name),
        "stage": int(msg.stage),
        "theta": [float(w) for w in msg.theta],
        "digest": str(msg.digest),
        "cycle": int(msg.header.stamp.sec) * 10 + int(msg.header.stamp.nanosec) // 100_000_000,
    }


# --- the verdict ------------------------------------------------------------------------
@dataclass(frozen=True)
class Agreement:
    """Whether the players of ``expected`` agree on (decision index, digest)."""

    expected: tuple[int, ...]
    statuses: Mapping[int, Mapping[str, Any]]  # unum -> status dict
    agree: bool = field(init=False)
    decision_index: int | None = field(init=False)  # of the majority
    digest: str = field(init=False)  # of the majority
    differ: tuple[int, ...] = field(init=False)  # reported, but not the majority's
    missing: tuple[int, ...] = field(init=False)  # never reported

    def __post_init__(self) -> None:
        got = {u: s for u, s in self.statuses.items() if u in self.expected}
        missing = tuple(u for u in self.expected if u not in got)
        keys = Counter((int(s["decision_index"]), str(s["digest"])) for s in got.values())
        if keys:
            # The majority; ties go to the later decision, then to the lowest digest.
            (index, digest), _ = max(keys.items(), key=lambda kv: (kv[1], kv[0][0],
                                                                   _neg(kv[0][1])))
        else:
            index, digest = None, ""
        differ = tuple(sorted(u for u, s in got.items()
                              if (int(s["decision_index"]), str(s["digest"]))
                              != (index, digest)))
        set_ = object.__setattr__
        set_(self, "decision_index", index)
        set_(self, "digest", digest)
        set_(self, "differ", differ)
        set_(self, "missing", missing)
        set_(self, "agree", bool(got) and not differ and not missing)

    @property
    def n_agree(self) -> int:
        return len(self.statuses) - len(self.differ) if self.statuses else 0

    def theta(self) -> list[float] | None:
        """Theta of a player of the majority (None when nobody reported)."""
        for u in sorted(self.statuses):
            if u not in self.differ:
                return [float(w) for w in self.statuses[u]["theta"]]
        return None

    def text(self) -> str:
        """``11/11 players agree at decision N: digest ...`` or what differs."""
        n = len(self.expected)
        if self.agree:
            return (f"{n}/{n} players agree at decision {self.decision_index}: "
                    f"digest {short(self.digest)}")
        parts = []
        if self.differ:
            details = ", ".join(
                f"{u} (decision {self.statuses[u]['decision_index']}, digest "
                f"{short(str(self.statuses[u]['digest']))})" for u in self.differ)
            parts.append(f"players differ: {details}")
        if self.missing:
            parts.append("no status from players " + ", ".join(map(str, self.missing)))
        if self.decision_index is not None:
            agreeing = len(self.statuses) - len(self.differ)
            parts.append(f"{agreeing}/{n} agree at decision {self.decision_index}: "
                         f"digest {short(self.digest)}")
        return "; ".join(parts) or "no status"

    def brief(self) -> str:
        """A few characters for the live status line."""
        n = len(self.expected)
        if self.agree:
            return f"agree {n}/{n} @{self.decision_index}"
        if self.missing and not self.differ:
            return f"status {n - len(self.missing)}/{n}"
        bad = ",".join(map(str, self.differ + self.missing))
        return f"DIFFER [{bad}] @{self.decision_index}"


def _neg(digest: str) -> tuple[int, ...]:
    return tuple(-ord(c) for c in digest)


# --- a rolling board of live statuses ---------------------------------------------------------
class StatusBoard:
    """The recent statuses of each player, by decision index; consistent snapshots."""

    def __init__(self, expected: Iterable[int] = ALL_UNUMS) -> None:
        self.expected = tuple(expected)
        self._by_unum: dict[int, OrderedDict[int, dict[str, Any]]] = {}
        self.latest: dict[str, Any] | None = None  # the last status received, any player

    def add(self, status: Mapping[str, Any]) -> None:
        unum = int(status["unum"])
        history = self._by_unum.setdefault(unum, OrderedDict())
        index = int(status["decision_index"])
        history[index] = dict(status)
        history.move_to_end(index)
        while len(history) > _HISTORY:
            history.popitem(last=False)
        self.latest = dict(status)

    def reported(self) -> tuple[int, ...]:
        return tuple(u for u in self.expected if u in self._by_unum)

    def common_index(self) -> int | None:
        """The latest decision index every expected player has reported, if any."""
        if len(self.reported()) < len(self.expected):
            return None
        common = None
        for u in self.expected:
            keys = set(self._by_unum[u])
            common = keys if common is None else common & keys
        return max(common) if common else None

    def snapshot(self) -> dict[int, dict[str, Any]]:
        """Every player's status at the common decision index, else its latest."""
        index = self.common_index()
        if index is not None:
            return {u: self._by_unum[u][index] for u in self.expected}
        return {u: next(reversed(h.values())) for u, h in self._by_unum.items()
                if u in self.expected}

    def agreement(self) -> Agreement:
        return Agreement(self.expected, self.snapshot())


# --- the final status files ---------------------------------------------------------------------
def final_status_path(folder: str | Path, unum: int) -> Path:
    return Path(folder) / f"final_status_player_{unum}.json"


def final_status_record(unum: int, cycle: int, time_over: bool,
                        status: Mapping[str, Any]) -> dict[str, Any]:
    """What a player node writes at the end: its status, theta also as ``float.hex``."""
    theta = [float(w) for w in status.get("theta", ())]
    return {
        "unum": unum, "cycle": cycle, "time_over": time_over,
        "decision_index": int(status.get("decision_index", 0)),
        "plan_id": int(status.get("plan_id", -1)),
        "plan_name": str(status.get("plan_name", "")),
        "stage": int(status.get("stage", -1)),
        "theta": theta, "theta_hex": [w.hex() for w in theta],
        "digest": str(status.get("digest", "")),
    }


def write_final_status(folder: str | Path, record: Mapping[str, Any]) -> Path:
    path = final_status_path(folder, int(record["unum"]))
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record, separators=(",", ":")) + "\n")
    tmp.replace(path)
    return path


def read_final_statuses(folder: str | Path,
                        unums: Iterable[int] = ALL_UNUMS) -> dict[int, dict[str, Any]]:
    """The final status files found in ``folder`` (unreadable or absent ones left out)."""
    out: dict[int, dict[str, Any]] = {}
    for u in unums:
        try:
            out[u] = json.loads(final_status_path(folder, u).read_text())
        except (OSError, ValueError):
            continue
    return out
