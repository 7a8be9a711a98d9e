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
_DOMAIN_IDS = range(1, 102)
_next_offset = itertools.count()


@contextmanager
def reserve_domain_id() -> Iterator[int]:
    """Hold a machine-wide lock on a free domain id for the duration of the block.

    The search starts at an offset derived from the pid (times 7, so sessions
    with consecutive pids start apart) and advanced per test, so consecutive tests
    do not reuse a domain whose killed participants may still be announced; ids
    locked by any other process on the machine are skipped.
    """
    start = os.getpid() * 7 + next(_next_offset)
    lock_dir = Path(tempfile.gettempdir())
    for k in range(len(_DOMAIN_IDS)):
        domain_id = _DOMAIN_IDS[(start + k) % len(_DOMAIN_IDS)]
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
    raise RuntimeError(f"every ROS domain id in {_DOMAIN_IDS} is in use by other test runs")
