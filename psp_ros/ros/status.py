"""Do the 11 learners agree? PlanStatus bookkeeping shared by the launcher and ``team status``.

Each player node runs its own copy of the PSP learner; they stay identical because they
see the same states and draw from the same seeded stream, never by talking. PlanStatus
(one per decision, per player) is how an observer checks that: at the same decision
index every player must report the same learner digest.

``StatusBoard`` keeps the last few statuses of each player by decision index, so a
consistent snapshot can be taken even while the 11 messages of one decision are still
arriving: the latest decision index that every player has reported. ``Agreement`` is
the verdict on such a snapshot, with the one-line text the tools print.

Each status is a ``PlayerStatus``: one player's PlanStatus (``PlayerStatus.from_msg``),
or its team's ``PlanningStatus`` with the player's unum and cycle. At TIME_OVER every
player node also writes its final status to ``final_status_player_N.json``
(``PlayerStatus.to_record``: theta as ``float.hex`` too, so ``from_record`` reads it
back exactly), which is what the launcher's end-of-match check and the equivalence
test compare.
"""

from __future__ import annotations

import json
from collections import Counter, OrderedDict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from psp_ros.sim.state import CYCLES_PER_SECOND

if TYPE_CHECKING:
    from psp_ros.teams.planning import PlanningStatus

ALL_UNUMS = tuple(range(1, 12))
DIGEST_SHORT = 12
_HISTORY = 64  # decisions kept per player


def short(digest: str) -> str:
    return digest[:DIGEST_SHORT]


def theta_text(theta: Iterable[float], digits: int = 4) -> str:
    return "[" + ", ".join(f"{float(w):+.{digits}f}" for w in theta) + "]"


_NANOSECONDS_PER_CYCLE = 1_000_000_000 // CYCLES_PER_SECOND


# --- one player's status ------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class PlayerStatus:
    """One player's learner status: a PlanStatus it published after a decision, or the
    final status it wrote at the end (then ``time_over`` says how the match ended)."""

    unum: int  # the player's uniform number, 1..11
    # Simulated cycle: of the decision (the PlanStatus stamp), or the last cycle the
    # player answered (a final status).
    cycle: int
    decision_index: int  # decisions taken so far by the player's learner
    plan_id: int  # index of the running plan in the plan pool, -1 when none runs
    plan_name: str  # name of the running plan, "" when none runs
    stage: int  # index of the running stage of that plan, -1 when none runs
    theta: tuple[float, ...]  # the policy weights, one per plan feature (dimensionless)
    digest: str  # hex digest of the learner state (theta, decision index, running plan)
    # A final status: True if written at TIME_OVER, False if the player was stopped
    # before; None for a live status (a PlanStatus message).
    time_over: bool | None = None
    # Who plays which role of the running plan ("ROLE=UNUM"); () when none runs. Live
    # only: a final status file leaves it out (``to_record``; the digest covers the
    # running plan).
    roles: tuple[str, ...] = ()

    @classmethod
    def from_msg(cls, msg: Any) -> PlayerStatus:
        """A PlanStatus message (its stamp gives the cycle)."""
        stamp = msg.header.stamp
        return cls(unum=int(msg.unum),
                   cycle=int(stamp.sec) * CYCLES_PER_SECOND
                   + int(stamp.nanosec) // _NANOSECONDS_PER_CYCLE,
                   decision_index=int(msg.decision_index), plan_id=int(msg.plan_id),
                   plan_name=str(msg.plan_name), stage=int(msg.stage),
                   theta=tuple(float(w) for w in msg.theta), digest=str(msg.digest),
                   roles=tuple(str(r) for r in getattr(msg, "roles", ())))

    @classmethod
    def from_planning(cls, unum: int, cycle: int, status: PlanningStatus,
                      time_over: bool | None = None) -> PlayerStatus:
        """Player ``unum``'s copy of its team's ``status`` at ``cycle``."""
        return cls(unum=int(unum), cycle=int(cycle), decision_index=status.decision_index,
                   plan_id=status.plan_id, plan_name=status.plan_name, stage=status.stage,
                   theta=tuple(float(w) for w in status.theta), digest=status.digest,
                   time_over=time_over, roles=tuple(status.roles))

    def to_record(self) -> dict[str, Any]:
        """The JSON object of a final status file: theta also as ``float.hex``, exact
        (``time_over`` left out of a live status, which has none)."""
        theta = [float(w) for w in self.theta]
        record: dict[str, Any] = {"unum": self.unum, "cycle": self.cycle}
        if self.time_over is not None:
            record["time_over"] = self.time_over
        record.update(decision_index=self.decision_index, plan_id=self.plan_id,
                      plan_name=self.plan_name, stage=self.stage, theta=theta,
                      theta_hex=[w.hex() for w in theta], digest=self.digest)
        return record

    @classmethod
    def from_record(cls, record: Any) -> PlayerStatus:
        """The status of a ``to_record`` object (a final status file's JSON), theta from
        ``theta_hex`` where it is there (exact), else from ``theta``.

        Raises ValueError, saying what is wrong, for anything else: not an object, a
        field missing or of the wrong type, a unum out of 1..11, a negative cycle or
        decision index, a ``theta_hex`` entry that is no ``float.hex``, or a ``theta``
        that is not the ``theta_hex`` it sits beside.
        """
        if not isinstance(record, Mapping):
            raise ValueError(f"a status record is a JSON object, not {type(record).__name__}")
        unum = _field(record, "unum", int)
        if unum not in ALL_UNUMS:
            raise ValueError(f"status record: unum {unum} is not in 1..{ALL_UNUMS[-1]}")
        cycle = _field(record, "cycle", int)
        decision_index = _field(record, "decision_index", int)
        for name, value in (("cycle", cycle), ("decision_index", decision_index)):
            if value < 0:
                raise ValueError(f"status record: {name} {value} is negative")
        time_over = _field(record, "time_over", bool) if "time_over" in record else None
        return cls(unum=unum, cycle=cycle, decision_index=decision_index,
                   plan_id=_field(record, "plan_id", int),
                   plan_name=_field(record, "plan_name", str),
                   stage=_field(record, "stage", int), theta=_record_theta(record),
                   digest=_field(record, "digest", str), time_over=time_over)


def _field(record: Mapping[str, Any], name: str, kind: type) -> Any:
    if name not in record:
        raise ValueError(f"status record: no {name!r}")
    value = record[name]
    # bool is an int in Python, not in the record
    if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
        raise ValueError(f"status record: {name} is {value!r}, not {kind.__name__}")
    return value


def _record_theta(record: Mapping[str, Any]) -> tuple[float, ...]:
    plain = None
    if "theta" in record:
        plain = record["theta"]
        if not isinstance(plain, list) or not all(
                isinstance(w, int | float) and not isinstance(w, bool) for w in plain):
            raise ValueError(f"status record: theta is {plain!r}, not a list of numbers")
        plain = tuple(float(w) for w in plain)
    if "theta_hex" not in record:
        if plain is None:
            raise ValueError("status record: neither 'theta_hex' nor 'theta'")
        return plain
    hexes = record["theta_hex"]
    if not isinstance(hexes, list) or not all(isinstance(h, str) for h in hexes):
        raise ValueError(f"status record: theta_hex is {hexes!r}, not a list of strings")
    try:
        theta = tuple(float.fromhex(h) for h in hexes)
    except ValueError:
        raise ValueError(f"status record: theta_hex {hexes!r} holds a string that is no "
                         f"float.hex") from None
    if plain is not None and [w.hex() for w in plain] != [w.hex() for w in theta]:
        raise ValueError(f"status record: theta {list(plain)!r} is not theta_hex {hexes!r}")
    return theta


# --- the verdict ------------------------------------------------------------------------
@dataclass(frozen=True)
class Agreement:
    """Whether the players of ``expected`` agree on (decision index, digest)."""

    expected: tuple[int, ...]
    statuses: Mapping[int, PlayerStatus]  # unum -> status
    agree: bool = field(init=False)
    decision_index: int | None = field(init=False)  # of the majority
    digest: str = field(init=False)  # of the majority
    differ: tuple[int, ...] = field(init=False)  # reported, but not the majority's
    missing: tuple[int, ...] = field(init=False)  # never reported

    def __post_init__(self) -> None:
        got = {u: s for u, s in self.statuses.items() if u in self.expected}
        missing = tuple(u for u in self.expected if u not in got)
        keys = Counter((s.decision_index, s.digest) for s in got.values())
        if keys:
            # The majority; ties go to the later decision, then to the lowest digest.
            (index, digest), _ = max(keys.items(), key=lambda kv: (kv[1], kv[0][0],
                                                                   _neg(kv[0][1])))
        else:
            index, digest = None, ""
        differ = tuple(sorted(u for u, s in got.items()
                              if (s.decision_index, s.digest) != (index, digest)))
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
                return list(self.statuses[u].theta)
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
                f"{u} (decision {self.statuses[u].decision_index}, digest "
                f"{short(self.statuses[u].digest)})" for u in self.differ)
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
        self._by_unum: dict[int, OrderedDict[int, PlayerStatus]] = {}
        self.latest: PlayerStatus | None = None  # the last status received, any player

    def add(self, status: PlayerStatus) -> None:
        history = self._by_unum.setdefault(status.unum, OrderedDict())
        index = status.decision_index
        history[index] = status
        history.move_to_end(index)
        while len(history) > _HISTORY:
            history.popitem(last=False)
        self.latest = status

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

    def snapshot(self) -> dict[int, PlayerStatus]:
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


def write_final_status(folder: str | Path, status: PlayerStatus) -> Path:
    """Write player ``status.unum``'s final status file (``to_record``), atomically."""
    if status.time_over is None:
        raise ValueError("a final status says whether the match reached TIME_OVER: "
                         "time_over is True or False, not None")
    path = final_status_path(folder, status.unum)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(status.to_record(), separators=(",", ":")) + "\n")
    tmp.replace(path)
    return path


def read_final_statuses(folder: str | Path,
                        unums: Iterable[int] = ALL_UNUMS) -> dict[int, PlayerStatus]:
    """The final status files found in ``folder``; absent, unreadable or malformed ones
    (not JSON, not a status record, or another player's) are left out."""
    out: dict[int, PlayerStatus] = {}
    for u in unums:
        try:
            status = PlayerStatus.from_record(
                json.loads(final_status_path(folder, u).read_text()))
        except (OSError, ValueError):
            continue
        if status.unum == u:
            out[u] = status
    return out
