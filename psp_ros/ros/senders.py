"""Who may drive a topic: each sample's publisher, bound to the node the match expects.

Anything in a ROS domain can publish on a match's topics: a test script, a second copy
of a player, a bag replayed into the wrong domain, a second opponent started by
mistake. Without a check the referee takes their commands and the players answer
their world states, and the learners learn from a match nobody played. So every
receiver that drives the match (the referee's command subscriptions, each player's
world-state subscription) binds each topic to one publisher, identified by the
endpoint GID that comes with every sample, and ignores, counts and names the rest.

``SenderBinding`` is the rule, without ROS; the node passes it each sample's GID and
the name of the node that owns it (looked up on the graph once per new GID, never per
message: ``GidNames``).
- The expected node's first publisher is bound. ``expected=None`` binds the first
  publisher of any name (an external opponent that someone else wrote).
- Another publisher of the expected name replaces the bound one only when the bound
  one has ``stalled`` (the receiver says when: the referee, when the open cycle was
  republished and the bound node has not answered it; so a respawned or swapped node
  takes over as the lockstep protocol asks for it). While the bound one is live and
  has ``answered`` what the other also sends, the other is foreign (a second copy of
  a player); in between, its sample is ignored uncounted.
- A publisher of another name is foreign: its samples are ignored and counted by
  node name, and ``new_foreign`` names each the first time it is seen.
- A GID the graph does not name yet (discovery is behind the data) is neither: the
  sample is ignored, and the lockstep republish brings it again.

This guards against mistakes, not attacks: a peer can forge a node name (docs/ros.md,
"What is protected").
"""

from __future__ import annotations

import enum
from collections import Counter
from collections.abc import Callable, Iterable


class Sender(enum.Enum):
    """Whose sample it is."""

    BOUND = "bound"  # the bound publisher: use it
    FOREIGN = "foreign"  # another node's: ignore it, counted
    UNKNOWN = "unknown"  # not named on the graph yet: ignore it this once


class SenderBinding:
    """The publisher one topic listens to. ``topic`` names it in messages only."""

    def __init__(self, topic: str, expected: str | None) -> None:
        self.topic = topic
        self.expected = expected
        self.bound: bytes | None = None
        self.bound_name = ""
        self.binds = 0  # how many publishers were bound, the first one included
        self.foreign: Counter[str] = Counter()  # node name -> samples ignored
        self.unknown = 0  # samples of a GID the graph did not name yet
        self._new_foreign: list[str] = []

    def judge(self, gid: bytes, name: str | None, *, stalled: bool = False,
              answered: bool = False) -> Sender:
        """Whose is a sample of publisher ``gid``, of node ``name`` (None: not known yet).

        ``stalled``: the bound publisher is not answering (it may be replaced);
        ``answered``: it has just sent what this sample also claims to be (a second live
        publisher of the expected name is then foreign, not a replacement).
        """
        if gid == self.bound:
            return Sender.BOUND
        if name is None:
            self.unknown += 1
            return Sender.UNKNOWN
        if self.expected is None or name == self.expected:
            if self.bound is None or stalled:
                self.bound, self.bound_name = gid, name
                self.binds += 1
                return Sender.BOUND
            if not answered:
                return Sender.UNKNOWN  # maybe the bound one's successor: not yet
        if name not in self.foreign:
            self._new_foreign.append(name)
        self.foreign[name] += 1
        return Sender.FOREIGN

    def expect(self, expected: str | None) -> None:
        """From now on the topic belongs to node ``expected`` (None: to the first
        publisher of any name). A bound publisher of another name is let go: its
        samples are then foreign; the next publisher of the expected name is bound."""
        self.expected = expected
        if expected is not None and self.bound is not None and self.bound_name != expected:
            self.bound, self.bound_name = None, ""

    def new_foreign(self) -> list[str]:
        """The foreign nodes seen since the last call (each once, ever)."""
        names, self._new_foreign = self._new_foreign, []
        return names

    @property
    def foreign_samples(self) -> int:
        return sum(self.foreign.values())


def gid_key(gid: Iterable[int] | bytes) -> bytes:
    """A GID as the key both ends use: rclpy gives a sample's as bytes, the graph's
    endpoint info as a list of ints, of the same 16 bytes."""
    return bytes(gid)[:16]


class GidNames:
    """The node that owns each publisher GID of a topic, from the graph, cached.

    ``lookup(topic)`` returns the topic's publishers as (GID, fully qualified node
    name) pairs (the node's ``get_publishers_info_by_topic``). It is asked only for a
    GID not seen before, and at most once per ``min_interval`` seconds per topic (a
    flood from one GID the graph does not show yet costs no flood of graph queries).
    """

    def __init__(self, lookup: Callable[[str], Iterable[tuple[bytes, str]]],
                 clock: Callable[[], float], min_interval: float = 0.1) -> None:
        self._lookup = lookup
        self._clock = clock
        self._min_interval = min_interval
        self._names: dict[bytes, str] = {}
        self._asked: dict[str, float] = {}
        self.lookups = 0

    def name(self, topic: str, gid: bytes) -> str | None:
        """The node owning publisher ``gid`` of ``topic``; None while the graph lacks it."""
        name = self._names.get(gid)
        if name is not None:
            return name
        now = self._clock()
        last = self._asked.get(topic)
        if last is not None and now - last < self._min_interval:
            return None
        self._asked[topic] = now
        self.lookups += 1
        for endpoint, owner in self._lookup(topic):
            self._names[gid_key(endpoint)] = owner
        return self._names.get(gid)


def node_fqn(namespace: str, name: str) -> str:
    """``/psp/player_3`` from the namespace and the name (the root namespace is ``/``)."""
    return f"{namespace.rstrip('/')}/{name}"
