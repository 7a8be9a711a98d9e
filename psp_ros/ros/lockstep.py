"""The lockstep protocol, without ROS (sans-I/O): the referee's side (``Lockstep``) and
the responders' (``responder_step``: how a player or the opponent meets each world
state, and how a restarted one gets back into step).

The referee node publishes cycle t and feeds this class what arrives: each command
(already decoded), the clock's ticks and the lockstep deadline. The class answers what
to do: whether every expected node has answered (step now), whether to republish the
open cycle, whether to kick off. It holds the commands of the open cycle and every
counter of the protocol. The node only moves bytes and runs the timers, so every rule
here is tested with plain pytest and a fake clock (test/ros/test_lockstep.py).

The rules:
- **Open a cycle** (``open``): the commands of every expected node are missing; the
  others (players the match does not control, an opponent not expected) are no-ops.
- **Accept** the first command of the open cycle from each expected node. Anything
  else is dropped and counted by reason (``DROP_REASONS``): wrong side, a uniform
  number that is not the topic's, a player the referee does not control, a cycle
  already closed (``stale_cycle``) or not yet open (``future_cycle``), a second
  command for the same cycle (``duplicate``), an undecodable message (``malformed``,
  counted by the node through ``malformed()``).
- **Repeats are the protocol, not faults.** A cycle still open after
  ``republish_after`` seconds is published again (``tick``), so a node that joined
  late, was restarted or lost a message answers it; the nodes that had answered it
  answer again. Such answers to a republished cycle, whether it is still open or
  already closed, are counted as ``repeats``.
- **Step** when every expected node has answered, or (``deadline``) when
  ``timeout`` seconds have passed since the cycle opened: each node still missing
  gets a no-op for the cycle and a miss (``close``). Misses are never silent: per
  player, per opponent gap ([first, last] cycles), and the count of cycles missed.
- **Never step without a node that may still answer.** ``timeout`` is long (60 s by
  default): long enough for a crashed node to be restarted and catch up from its
  checkpoint (psp_ros.ros.checkpoints), so that the match goes on exactly as if it had
  not crashed, and for lost messages to be sent again. A node that lets the timeout
  pass is **absent**: it gets a no-op and a miss every cycle, without a wait, until it
  answers a cycle again. A node the open cycle has waited for ``silent_after`` seconds
  or more is **silent** (``silent``): named on /diagnostics, and restarted by the
  launcher after its ``restart_silent``.
- **Who may answer** is decided before any of this (psp_ros/ros/senders.py): a
  command from a publisher that is not the match's node for its topic is ``foreign``.
  A node may be replaced (respawned, swapped) only while it is ``stalled``.
- **Kick-off.** Before it the referee republishes cycle 0 every tick until every
  expected node has answered once, or until ``startup_timeout``; ``tick`` says when.
  A node that has not answered by then is absent from the kick-off on.
"""

from __future__ import annotations

import enum
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, UNUMS, Commands, Side

DROP_REASONS = ("wrong_side", "unknown_unum", "not_controlled", "stale_cycle",
                "future_cycle", "duplicate", "malformed", "foreign")
OPPONENT = 0  # the key of the right team's command topic, beside the players' 1..11
REPUBLISHED_KEPT = 16  # the last republished cycles: a late repeat of an older one is a drop
_UNKNOWN_KIND = -1  # a kind byte above 127 is no command kind: the step rejects it
_DEADLINE_SLACK_S = 1e-3  # a timer that fires a hair early still ends the wait


class Receipt(enum.Enum):
    """What became of one command handed to ``Lockstep``."""

    ACCEPTED = "accepted"  # held for the open cycle
    REPEAT = "repeat"  # an answer to a republished cycle: expected, counted apart
    DROPPED = "dropped"  # counted in ``dropped`` under ``last_drop``


class Tick(enum.Enum):
    """What the node is to do at a tick of its clock."""

    NOTHING = "nothing"
    REPUBLISH = "republish"  # publish the open cycle again
    KICK_OFF = "kick_off"  # end the start-up: call ``kick_off``


class Lockstep:
    """The protocol state of one match: the open cycle, the held commands, the counters.

    ``left_unums``: the players whose commands the referee waits for (the others stand
    still); ``expect_opponent``: whether it waits for the right team's command.
    ``timeout``, ``republish_after`` and ``startup_timeout`` are seconds of the clock
    the node passes as ``now`` (time.monotonic in the node, a number in tests).
    ``lockstep=False`` (real-time mode) keeps the bookkeeping but never asks for a step:
    the node's timer steps every cycle period.
    """

    def __init__(self, left_unums: Iterable[int], expect_opponent: bool, *, timeout: float,
                 republish_after: float, startup_timeout: float, now: float,
                 lockstep: bool = True) -> None:
        unums = sorted(set(left_unums))
        bad = [u for u in unums if u not in UNUMS]
        if bad:
            raise ValueError(f"uniform numbers {bad} are not in {UNUMS[0]}..{UNUMS[-1]}")
        for name, value in (("timeout", timeout), ("republish_after", republish_after)):
            if not value > 0:
                raise ValueError(f"{name} must be > 0 s, got {value}")
        if not startup_timeout >= 0:  # 0: kick off at the first tick, whoever answered
            raise ValueError(f"startup_timeout must be >= 0 s, got {startup_timeout}")
        self.lockstep = lockstep
        self.timeout = timeout
        self.republish_after = republish_after
        self.controlled = np.zeros(N_PER_TEAM, dtype=bool)
        self.controlled[[u - 1 for u in unums]] = True
        self.expect_opponent = bool(expect_opponent)
        self.commands = Commands.idle(N_PLAYERS)  # the open cycle's, 22 rows
        self.cycle = 0
        self.waiting = False  # a cycle is open and not yet stepped
        self.starting = True  # before the kick-off
        self.held = np.zeros(N_PER_TEAM, dtype=bool)
        self.held_right = False
        self.absent = np.zeros(N_PER_TEAM, dtype=bool)  # not waited for (see above)
        self.absent_right = False
        self.open_since = now  # when the open cycle was first published
        self.missing = 0
        self.opened_at = now
        self.deadline_at = now
        self.startup_deadline = now + startup_timeout
        # Counters (never silent).
        self.misses_left = np.zeros(N_PER_TEAM, dtype=np.int64)
        self.right_gaps: list[list[int]] = []  # [first, last] cycles the opponent missed
        self.missed_cycles = 0
        self.dropped = dict.fromkeys(DROP_REASONS, 0)
        self.last_drop = ""  # the reason of the last DROPPED receipt
        self.repeats = 0
        self._republished: deque[int] = deque(maxlen=REPUBLISHED_KEPT)

    # --- the cycle ---------------------------------------------------------------------
    def open(self, cycle: int, now: float) -> None:
        """Cycle ``cycle`` was published: wait for the commands of every expected node."""
        cmd = self.commands
        cmd.kind[:] = 0
        cmd.power[:] = 0.0
        cmd.direction[:] = 0.0
        self.cycle = cycle
        self.held[:] = ~self.controlled
        self.held_right = not self.expect_opponent
        self.missing = int(np.count_nonzero(self.controlled & ~self.absent)) + \
            int(self.expect_opponent and not self.absent_right)
        self.waiting = True
        self.opened_at = now
        self.open_since = now
        self.deadline_at = now + self.timeout

    @property
    def complete(self) -> bool:
        """Every expected node has answered the open cycle."""
        return self.waiting and self.missing == 0

    @property
    def due(self) -> bool:
        """In the match, in lockstep, with every answer in: step now."""
        return self.lockstep and not self.starting and self.complete

    def close(self) -> Commands:
        """End the wait for the open cycle (to step it): the held commands, with a no-op
        and a miss for each expected node that has not answered."""
        self.waiting = False
        unanswered = ~self.held
        if unanswered.any() or not self.held_right:
            self.missed_cycles += 1
            self.misses_left += unanswered
            self.absent |= unanswered
            if not self.held_right:
                self._note_right_gap(self.cycle)
                self.absent_right = True
        return self.commands

    def deadline(self, now: float) -> bool:
        """The lockstep timer fired: whether the wait for the open cycle is over."""
        return self.lockstep and self.waiting and not self.starting \
            and now >= self.deadline_at - _DEADLINE_SLACK_S

    def tick(self, now: float, ready: bool = True) -> Tick:
        """The node's periodic tick. Before the kick-off: republish cycle 0 until every
        expected node has answered and ``ready`` (e.g. the recorder has cycle 0), or
        until the start-up time is over (KICK_OFF). In the match, in lockstep: republish
        a cycle still open after ``republish_after`` seconds."""
        if self.starting:
            if (self.complete and ready) or now >= self.startup_deadline:
                return Tick.KICK_OFF
            self.republishing()
            return Tick.REPUBLISH
        if self.lockstep and self.waiting and now - self.opened_at >= self.republish_after:
            self.republishing()
            self.opened_at = now
            return Tick.REPUBLISH
        return Tick.NOTHING

    def republishing(self) -> None:
        """The open cycle is being published again: answers to it are repeats."""
        if not self._republished or self._republished[-1] != self.cycle:
            self._republished.append(self.cycle)

    def kick_off(self) -> None:
        """End the start-up. In lockstep the node then steps cycle 0 (``close``); the
        nodes that have not answered are absent from now on (no wait for them)."""
        self.starting = False
        if self.waiting:
            self.absent |= ~self.held
            self.absent_right = self.absent_right or not self.held_right
            self.missing = 0

    # --- receiving ---------------------------------------------------------------------
    def player_command(self, topic_unum: int, side: int, unum: int, cycle: int, kind: int,
                       power: float, direction: float) -> Receipt:
        """A decoded command from player ``topic_unum``'s command topic."""
        if side != int(Side.LEFT):
            return self._drop("wrong_side")
        if unum != topic_unum:
            return self._drop("unknown_unum")
        i = unum - 1
        if not self.controlled[i]:
            return self._drop("not_controlled")
        receipt = self._check_cycle(cycle)
        if receipt is not None:
            return receipt
        if self.held[i]:
            return self._duplicate()
        cmd = self.commands
        cmd.kind[i] = kind if kind < 128 else _UNKNOWN_KIND
        cmd.power[i] = power
        cmd.direction[i] = direction
        self.held[i] = True
        if self.absent[i]:
            self.absent[i] = False  # back: waited for again from the next cycle
        else:
            self.missing -= 1
        return Receipt.ACCEPTED

    def team_command(self, side: int, cycle: int, commands: Iterable[Any]) -> Receipt:
        """A decoded right-team command: ``commands`` of 11 rows, each ending in
        (kind, power, direction)."""
        if side != int(Side.RIGHT):
            return self._drop("wrong_side")
        if not self.expect_opponent:
            return self._drop("not_controlled")
        receipt = self._check_cycle(cycle)
        if receipt is not None:
            return receipt
        if self.held_right:
            return self._duplicate()
        cmd = self.commands
        for i, row in enumerate(commands, start=N_PER_TEAM):
            kind, power, direction = row[-3:]
            cmd.kind[i] = kind if kind < 128 else _UNKNOWN_KIND
            cmd.power[i] = power
            cmd.direction[i] = direction
        self.held_right = True
        if self.absent_right:
            self.absent_right = False
        else:
            self.missing -= 1
        return Receipt.ACCEPTED

    def malformed(self) -> Receipt:
        """A message that could not be decoded."""
        return self._drop("malformed")

    def foreign(self) -> Receipt:
        """A message from a publisher that is not the match's node for its topic
        (psp_ros.ros.senders): ignored, counted."""
        return self._drop("foreign")

    def answered(self, key: int) -> bool:
        """Whether the node of ``key`` (a player's uniform number, or OPPONENT) has
        answered the open cycle."""
        return self.waiting and bool(self.held_right if key == OPPONENT else self.held[key - 1])

    def stalled(self, key: int) -> bool:
        """Whether the node of ``key`` is holding up the match: the open cycle went out
        again (``republish_after`` passed, or before the kick-off) and its answer is not
        in. Only then may another publisher of that node's name take its place."""
        return self.waiting and bool(self._republished) and \
            self._republished[-1] == self.cycle and not self.answered(key)

    def _check_cycle(self, cycle: int) -> Receipt | None:
        """None if ``cycle`` is the open one; else a repeat or a drop."""
        if self.waiting and cycle == self.cycle:
            return None
        if cycle in self._republished and cycle <= self.cycle:
            self.repeats += 1  # a late answer to a republished cycle
            return Receipt.REPEAT
        return self._drop("stale_cycle" if cycle < self.cycle or not self.waiting
                          else "future_cycle")

    def _duplicate(self) -> Receipt:
        if self._republished and self._republished[-1] == self.cycle:
            self.repeats += 1  # the node answers the republished cycle again
            return Receipt.REPEAT
        return self._drop("duplicate")

    def _drop(self, reason: str) -> Receipt:
        self.dropped[reason] += 1
        self.last_drop = reason
        return Receipt.DROPPED

    # --- what it tells ------------------------------------------------------------------
    def missing_names(self) -> list[str]:
        """The nodes that have not answered the open cycle (player_N, opponent)."""
        names = [f"player_{i + 1}" for i in np.flatnonzero(~self.held)]
        if not self.held_right:
            names.append("opponent")
        return names

    def silent(self, now: float, after: float) -> dict[str, float]:
        """The nodes the open cycle has waited for ``after`` seconds or more (and not
        given up on): name -> seconds waited. Nothing before the kick-off (a node
        that is still starting is not silent) or outside lockstep."""
        if not (self.lockstep and self.waiting) or self.starting:
            return {}
        waited = now - self.open_since
        if waited < after:
            return {}
        names = [f"player_{i + 1}" for i in np.flatnonzero(~self.held & ~self.absent)]
        if not self.held_right and not self.absent_right:
            names.append("opponent")
        return dict.fromkeys(names, round(waited, 1))

    def absent_names(self) -> list[str]:
        """The nodes not waited for (they let a cycle's timeout pass, or missed the
        kick-off) until they answer again."""
        names = [f"player_{i + 1}" for i in np.flatnonzero(self.absent & self.controlled)]
        if self.absent_right and self.expect_opponent:
            names.append("opponent")
        return names

    def saved_counters(self) -> dict[str, Any]:
        """The counters a checkpoint keeps (``restore_counters`` puts them back)."""
        return {"misses_left": self.misses_left.copy(), "right_gaps": [list(g) for g in
                                                                        self.right_gaps],
                "missed_cycles": self.missed_cycles, "dropped": dict(self.dropped),
                "repeats": self.repeats}

    def restore_counters(self, saved: dict[str, Any]) -> None:
        self.misses_left = np.array(saved["misses_left"], dtype=np.int64)
        self.right_gaps = [list(g) for g in saved["right_gaps"]]
        self.missed_cycles = int(saved["missed_cycles"])
        self.dropped = {**dict.fromkeys(DROP_REASONS, 0), **saved["dropped"]}
        self.repeats = int(saved["repeats"])

    def answered_unums(self) -> list[int]:
        """The controlled players whose command for the open cycle is in."""
        return (np.flatnonzero(self.held & self.controlled) + 1).tolist()

    def _note_right_gap(self, cycle: int) -> None:
        gaps = self.right_gaps
        if gaps and gaps[-1][1] == cycle - 1:
            gaps[-1][1] = cycle
        else:
            gaps.append([cycle, cycle])

    @property
    def misses_right(self) -> int:
        """Cycles the opponent missed (the lengths of its gaps)."""
        return sum(last - first + 1 for first, last in self.right_gaps)

    def counters(self) -> dict[str, Any]:
        """The protocol's counters, as the match summary gives them."""
        return {
            "misses": {
                "total": int(self.misses_left.sum()) + self.misses_right,
                "cycles": self.missed_cycles,
                "left": {str(u): int(m) for u, m in enumerate(self.misses_left, start=1)},
                "right": self.misses_right,
                "right_gaps": [list(g) for g in self.right_gaps],
            },
            "dropped": dict(self.dropped),
            "repeats": self.repeats,
        }


# --- the responders' side -------------------------------------------------------------
class Reply(enum.Enum):
    """What a player or opponent node does with one world state (``responder_step``)."""

    PLAY = "play"  # a new cycle, in step: act on it and answer
    REPEAT = "repeat"  # the cycle last answered, published again: the same answer
    IGNORE = "ignore"  # an older cycle, or one of a catch-up under way: no answer
    LOAD = "load"  # load the checkpoint ``checkpoint``, then play this cycle
    CATCH_UP = "catch_up"  # (load ``checkpoint`` if given, then) replay the history from
    #                       cycle ``first`` to this one, then answer it


@dataclass(frozen=True, slots=True)
class Step:
    """``responder_step``'s answer."""

    reply: Reply
    checkpoint: int | None = None  # the node's own checkpoint to load first
    first: int | None = None  # CATCH_UP: the first cycle to ask the referee's history for


def responder_step(cycle: int, last_cycle: int, *, catching_up: bool = False,
                   checkpoints: Sequence[int] | None = None) -> Step:
    """How a responder (psp_ros.ros.runtime.LockstepResponder) meets the world state of
    ``cycle``, having played up to ``last_cycle`` (-1: none yet).

    Without ``checkpoints`` (None: the node keeps none) a node answers each new cycle
    once, repeats its answer to a republished one and ignores older ones; it plays on
    from whatever cycle comes next. With them (the cycles of its checkpoints on disk):
    - a node that has played nothing yet, in a match past cycle 0, loads its latest
      checkpoint at or before ``cycle`` and catches up from there (a restarted node); with
      no checkpoint of its own (it never played this match) it plays from ``cycle``;
    - a node that sees a gap after ``last_cycle`` catches up from the cycle after it;
    - an older cycle than its last means the referee resumed from its checkpoint there:
      the node loads its own of that cycle and plays it again (without one it ignores
      the referee until it is past ``last_cycle``);
    - while a catch-up is under way (``catching_up``) every state is ignored: the
      referee republishes the open cycle, which is answered once caught up.
    """
    if catching_up:
        return Step(Reply.IGNORE)
    if cycle == last_cycle:
        return Step(Reply.REPEAT)
    if cycle == last_cycle + 1 or (checkpoints is None and cycle > last_cycle):
        return Step(Reply.PLAY)
    if cycle < last_cycle:
        if checkpoints is not None and cycle in checkpoints:
            return Step(Reply.LOAD, checkpoint=cycle)
        return Step(Reply.IGNORE)
    if last_cycle >= 0:
        return Step(Reply.CATCH_UP, first=last_cycle + 1)
    own = [c for c in checkpoints or () if c <= cycle]
    if not own:
        return Step(Reply.PLAY)  # joins a match it never played: from here
    latest = max(own)
    if latest == cycle:
        return Step(Reply.LOAD, checkpoint=latest)
    return Step(Reply.CATCH_UP, checkpoint=latest, first=latest)
