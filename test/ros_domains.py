"""Machine-wide reservation of private ROS domain ids for the tests that start real
rclpy processes (test/ros and test/nodes share it, so they never share a domain)."""

from __future__ import annotations

import fcntl
import itertools
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

# Domain ids 1..101: 0 is the default that interactive sessions use, and above
# 101 the DDS port ranges of a Linux host start to overlap the ephemeral ports.
# PSP_ROS_TEST_DOMAINS=FIRST-LAST narrows them (a CI runner's share of the machine, or
# ids kept clear of a match someone runs by hand: the locks only see test runs). A
# narrow range reuses an id sooner after a test released it.
DOMAINS_ENV = "PSP_ROS_TEST_DOMAINS"
_next_offset = itertools.count()


def domain_ids(env: dict[str, str] | None = None) -> range:
    """The ids the tests may take: 1-101, or PSP_ROS_TEST_DOMAINS=FIRST-LAST within it."""
    text = (os.environ if env is None else env).get(DOMAINS_ENV, "").strip()
    if not text:
        return range(1, 102)
    first, sep, last = text.partition("-")
    try:
        ids = range(int(first), int(last if sep else first) + 1)
    except ValueError:
        ids = range(0)
    if not ids or ids[0] < 1 or ids[-1] > 101:
        raise RuntimeError(f"{DOMAINS_ENV}={text!r}: expected FIRST-LAST within 1-101, "
                           f"e.g. 90-99")
    return ids


@contextmanager
def reserve_domain_id() -> Iterator[int]:
    """Hold a machine-wide lock on a free domain id for the duration of the block.

    The search starts at an offset derived from the pid (times 7, so sessions
    with consecutive pids start apart) and advanced per test, so consecutive tests
    do not reuse a domain whose killed participants may still be announced; ids
    locked by any other process on the machine are skipped.
    """
    ids = domain_ids()
    start = os.getpid() * 7 + next(_next_offset)
    lock_dir = Path(tempfile.gettempdir())
    for k in range(len(ids)):
        domain_id = ids[(start + k) % len(ids)]
        lock = open(lock_dir / f"psp_ros_test_domain_{domain_id}.lock", "a")  # noqa: SIM115
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            continue
        try:
            yield domain_id
        finally:
            lock.close()  # releases the flock
        return
    raise RuntimeError(f"every ROS domain id {ids[0]}-{ids[-1]} is in use by other test runs")
