"""``psp-ros bench network``'s options, and the network namespaces it plays in
(psp_ros.launch.netns): removed after a failure, and a dead owner's swept away.

The namespace tests need root and ``ip`` (they skip, saying why, elsewhere); they start
no ROS process. The match across namespaces is test/nodes/test_nodes_multihost.py.
"""

from __future__ import annotations

import argparse
import os
import subprocess

import pytest

from psp_ros.cli.bench_network import loss_levels
from psp_ros.launch import netns


def test_loss_levels() -> None:
    assert loss_levels("0,1,5") == [0.0, 1.0, 5.0]
    assert loss_levels("0, 0.5") == [0.0, 0.5]
    for bad in ("", "x", "1,1", "-1", "101", "0.05"):
        with pytest.raises(argparse.ArgumentTypeError):
            loss_levels(bad)


def _need_namespaces() -> None:
    reason = netns.unavailable_reason(loss=True)
    if reason is not None:
        pytest.skip(reason)


@pytest.mark.system
def test_a_failure_inside_leaves_no_namespace() -> None:
    _need_namespaces()
    names: set[str] = set()
    with pytest.raises(RuntimeError, match="inside"), netns.netns_pair() as pair:
        names = {pair.a, pair.b}
        assert names <= set(netns.namespaces())
        pair.set_loss(1000)  # everything across the link dropped: a UDP probe is lost
        probe = ["python3", "-c", "import socket; s = socket.socket(socket.AF_INET, "
                 f"socket.SOCK_DGRAM); s.sendto(b'x', ('{pair.addr_b}', 9))"]
        subprocess.run(pair.exec_argv(pair.a, probe), check=True, timeout=30)
        assert pair.dropped() == 1
        raise RuntimeError("a failure inside")
    assert names and not names & set(netns.namespaces())


@pytest.mark.system
def test_namespaces_of_a_dead_owner_are_swept() -> None:
    _need_namespaces()
    dead = subprocess.Popen(["true"])
    dead.wait()
    mine, theirs = f"{netns.PREFIX}{os.getpid()}_99_a", f"{netns.PREFIX}{dead.pid}_0_a"
    for name in (mine, theirs):
        subprocess.run(["ip", "netns", "add", name], check=True, timeout=30)
    try:
        assert theirs in netns.sweep_leftovers()
        left = set(netns.namespaces())
        assert theirs not in left and mine in left  # a live owner's stay
    finally:
        for name in (mine, theirs):
            subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=30)
