"""``topic list`` / ``node list`` answer once discovery has settled (psp_ros.cli.topic)."""

from __future__ import annotations

import time

from psp_ros.cli.topic import Graph


class _Discovering:
    """A graph node whose view gains a node at given times (seconds after creation)."""

    def __init__(self, arrivals: list[float]) -> None:
        self.start = time.monotonic()
        self.arrivals = arrivals

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        now = time.monotonic() - self.start
        return [(f"player_{k}", "/psp") for k, t in enumerate(self.arrivals) if t <= now]

    def get_topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        return []


class _Executor:
    def spin_until_future_complete(self, future: object, timeout_sec: float) -> None:
        time.sleep(timeout_sec)


def test_settle_waits_for_a_late_node_then_reports_stable() -> None:
    node = _Discovering([0.0, 0.15])  # the second answers late
    g = Graph(node, _Executor())
    assert g.settle(quiet=0.3, limit=2.0, step=0.05) is True
    assert len(node.get_node_names_and_namespaces()) == 2
    assert time.monotonic() - node.start >= 0.15 + 0.3


def test_settle_gives_up_at_its_limit_and_says_so() -> None:
    node = _Discovering([0.1 * k for k in range(100)])  # never quiet for 0.3 s
    g = Graph(node, _Executor())
    started = time.monotonic()
    assert g.settle(quiet=0.3, limit=0.6, step=0.05) is False
    assert time.monotonic() - started < 1.5
