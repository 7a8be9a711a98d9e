"""Makes test/'s shared helper modules (ros_domains) importable from every sub-folder,
puts every test in a private ROS domain, and gives in-process rclpy tests an
initialised context there; after each test, what its killed nodes left in /dev/shm
goes."""

import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from ros_domains import reserve_domain_id

from psp_ros.ros.shm import remove_leftovers

# A shell without job control starts a background job (``make test &``) with SIGINT
# ignored, and every child inherits that: the tests of what Ctrl-C does would see their
# node and experiment processes ignore it. Children of this process get it back.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def ros_env(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, str]]:
    """This test's ROS environment, applied to os.environ (so to every child process):
    a domain id no other test run holds, discovery on this host only.

    Every test gets it, not only those that mean to start nodes: one that would start
    them only if the product regressed (a launch that should be refused) must not join
    whatever domain the shell has, perhaps a match someone is running.
    """
    with reserve_domain_id() as domain_id:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain_id))
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        monkeypatch.setenv("PYTHONUNBUFFERED", "1")
        # A graph daemon the test's verbs start ends with the test (below), and by
        # itself if the run is killed.
        monkeypatch.setenv("PSP_ROS_DAEMON_IDLE", "300")
        monkeypatch.delenv("PSP_ROS_NO_DAEMON", raising=False)
        for var in ("ROS_STATIC_PEERS", "ROS_LOCALHOST_ONLY", "PSP_ROS_PARENT_PID"):
            monkeypatch.delenv(var, raising=False)
        try:
            yield dict(os.environ)
        finally:
            from psp_ros.cli.daemon import stop

            stop()  # before the domain is free for the next test
    # Over shared memory (LOCALHOST), a node the test killed leaves its Fast DDS files
    # in /dev/shm: remove what no live process holds (psp_ros.ros.shm).
    remove_leftovers()


@pytest.fixture
def context(ros_env: dict[str, str]) -> Iterator[object]:
    """An initialised ``rclpy.Context`` in this test's private domain (``ros_env``),
    shut down afterwards."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)
