"""A node's own checkpoints on disk, without ROS: how a crashed node comes back.

Every node of a lockstep match (referee, players, opponent) saves its state at the same
cycles, every ``checkpoint_every`` (``due``): the referee before it waits for a cycle's
commands, each responder before it acts on that cycle's world state. A checkpoint
"at cycle c" is therefore, for every node, the state from which cycle c is played.

- A restarted **player or opponent** loads its latest checkpoint c and replays the world
  states c..t-1 that the referee announces (its history service) through its own
  brain, then answers the open cycle t as if it had never stopped. Nothing but its
  own file and the referee's public world states is used: no learner state, gradient
  or theta crosses the wire.
- A restarted **referee** (``resume``) loads its latest checkpoint c and publishes
  cycle c again; every responder, already past c, goes back to its own checkpoint at c
  and the match is replayed from there, exactly as it went the first time.

A file is ``DIR/NAME.CYCLE.ckpt``: one JSON header line (its fingerprint, the node's
configuration that must match for the state to be this node's, and the cycle), then
the payload. Written to a temporary file and renamed, so a crash mid-write leaves
the previous checkpoint whole. The last ``keep`` are kept.
"""

from __future__ import annotations

import json
import os
import re
import signal
from dataclasses import dataclass
from pathlib import Path

CHECKPOINT_EVERY = 500  # cycles (50 simulated seconds): a save costs a few ms a node
_SUFFIX = ".ckpt"


class CheckpointError(ValueError):
    """A checkpoint file that is not this node's, or not readable; the message says which."""


def due(cycle: int, every: int) -> bool:
    """Whether the nodes save a checkpoint at ``cycle`` (every > 0; cycle 0 included, so
    a node that crashes before the first period still has its start)."""
    return every > 0 and cycle % every == 0


@dataclass(frozen=True, slots=True)
class Checkpoint:
    """One checkpoint read back: the cycle it is at and the node's payload."""

    cycle: int
    payload: bytes
    path: Path


class CheckpointStore:
    """The checkpoints of node ``name`` in ``folder`` whose configuration is ``fingerprint``.

    ``fingerprint`` is any text that changes when the saved state would no longer fit
    the node (its team, seed, plan pool, learner settings): a checkpoint of another
    configuration is refused, not loaded.
    """

    def __init__(self, folder: str | Path, name: str, fingerprint: str, keep: int = 3) -> None:
        if keep < 1:
            raise ValueError(f"keep must be >= 1, got {keep}")
        self.folder = Path(folder)
        self.name = re.sub(r"[^A-Za-z0-9_.-]", "_", name.strip("/"))
        self.fingerprint = fingerprint
        self.keep = keep
        self.saved = 0  # checkpoints written by this store

    def path(self, cycle: int) -> Path:
        return self.folder / f"{self.name}.{cycle}{_SUFFIX}"

    def save(self, cycle: int, payload: bytes) -> Path:
        """Write the checkpoint at ``cycle`` (atomically), then drop the oldest beyond
        ``keep``."""
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.path(cycle)
        tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
        header = json.dumps({"fingerprint": self.fingerprint, "cycle": cycle})
        with tmp.open("wb") as f:
            f.write(header.encode() + b"\n")
            f.write(payload)
        tmp.replace(path)
        self.saved += 1
        for old in self.cycles()[:-self.keep]:
            self.path(old).unlink(missing_ok=True)
        return path

    def cycles(self) -> list[int]:
        """The cycles of this node's checkpoints on disk, oldest first."""
        pattern = re.compile(rf"{re.escape(self.name)}\.(\d+){re.escape(_SUFFIX)}")
        if not self.folder.is_dir():
            return []
        found = (pattern.fullmatch(p.name) for p in self.folder.iterdir())
        return sorted(int(m.group(1)) for m in found if m)

    def load(self, cycle: int) -> Checkpoint:
        """The checkpoint at ``cycle``; CheckpointError if missing or not this node's."""
        path = self.path(cycle)
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise CheckpointError(f"checkpoint {path}: {exc.strerror or exc}") from None
        header, sep, payload = data.partition(b"\n")
        try:
            meta = json.loads(header) if sep else {}
        except ValueError:
            meta = {}
        if meta.get("cycle") != cycle or "fingerprint" not in meta:
            raise CheckpointError(f"checkpoint {path}: not a psp_ros checkpoint")
        if meta["fingerprint"] != self.fingerprint:
            raise CheckpointError(
                f"checkpoint {path} is of another configuration ({meta['fingerprint']}; "
                f"this node: {self.fingerprint}): start with a new checkpoint folder")
        return Checkpoint(cycle, payload, path)

    def latest(self, at_most: int | None = None) -> Checkpoint | None:
        """The newest checkpoint (at or before cycle ``at_most``), or None."""
        cycles = [c for c in self.cycles() if at_most is None or c <= at_most]
        return self.load(cycles[-1]) if cycles else None


CRASH_ENV = "PSP_ROS_CRASH_AT"


def crash_due(node: str, cycle: int, folder: str | Path, env: dict[str, str] | None = None
              ) -> int | None:
    """Fault injection for tests of the above: the signal node ``node`` is to send itself
    now, or None.

    ``PSP_ROS_CRASH_AT=player_3@640,referee@1200,player_1@1300:stop`` makes each named
    node SIGKILL itself (``:stop``: SIGSTOP, alive but silent, as a hung node) when it
    is about to play that cycle (a player or the opponent before it answers the cycle,
    the referee before it publishes it), once: a marker file in the node's checkpoint
    ``folder`` keeps the restarted node from doing it again there.
    """
    text = (os.environ if env is None else env).get(CRASH_ENV, "")
    if not text:
        return None
    wanted = f"{node}@{cycle}"
    for part in (p.strip() for p in text.split(",")):
        point, _, action = part.partition(":")
        if point != wanted:
            continue
        marker = Path(folder) / f"{node}.crashed-at-{cycle}"
        if marker.exists():
            return None
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.touch()
        return signal.SIGSTOP if action == "stop" else signal.SIGKILL
    return None
