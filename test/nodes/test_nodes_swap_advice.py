"""``psp-ros swap-opponent`` and ``psp-ros team status`` with no match: the same next
step (``graph_advice``: the match, its ROS domain, the discovery range)."""

from __future__ import annotations

import subprocess

import pytest
from nodes_harness import python_module

from psp_ros.cli.topic import graph_advice


def test_graph_advice_names_the_domain_and_the_discovery_range(monkeypatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    assert graph_advice() == (
        "Check that a match is running (psp-ros launch), in this ROS_DOMAIN_ID (42), with "
        "the same ROS_AUTOMATIC_DISCOVERY_RANGE; `psp-ros topic list` shows what is on the "
        "graph.")
    monkeypatch.delenv("ROS_DOMAIN_ID")
    assert "in this ROS_DOMAIN_ID (0 (unset))" in graph_advice("x")


@pytest.mark.ros
def test_swap_without_a_match_says_where_the_match_should_be(ros_env: dict[str, str]) -> None:
    result = subprocess.run(python_module("psp_ros.cli.main", "swap-opponent", "opp_b",
                                          "--timeout", "1"),
                            env=ros_env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 1, result.stderr  # nothing found
    domain = ros_env["ROS_DOMAIN_ID"]
    assert result.stderr.strip() == (
        "psp-ros swap-opponent: error: no launcher found on /psp/launcher/swap within "
        f"1 s. Check that a match is running (psp-ros launch), in this ROS_DOMAIN_ID "
        f"({domain}), with the same ROS_AUTOMATIC_DISCOVERY_RANGE; `psp-ros topic list` "
        f"shows what is on the graph.")
