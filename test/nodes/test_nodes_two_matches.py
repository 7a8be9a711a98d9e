"""A second match started in the same ROS domain is refused, with a message, before it
starts anything; the first goes on, untouched."""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from nodes_harness import python_module, read_summary, wait_for

from psp_ros.experiments.match import Match
from psp_ros.launch.monitor import ANOTHER_MATCH_WINDOW_S
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

# The first match has no cycle limit and is stopped by hand (SIGINT) once the second
# launcher has given up, so it is running whenever the second looks, at any machine
# speed (a fixed length had to be retuned three times as the match got faster).


@pytest.mark.ros
def test_a_second_match_in_the_same_domain_is_refused(launch: Callable) -> None:
    started = time.monotonic()
    first, first_dir = launch("first", max_cycles=0, players_per_process=11)
    referee_log = first_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off of the first match")
    # A launcher only looks for another match in its first seconds: the first one is
    # past that when the second starts (two started together would both stop).
    time.sleep(max(0.0, ANOTHER_MATCH_WINDOW_S + 1.0 - (time.monotonic() - started)))
    assert first.proc.poll() is None, "the first match ended before the second started"

    second, second_dir = launch("second", max_cycles=1000, players_per_process=11)
    code = second.wait(timeout=90)
    assert first.proc.poll() is None, "the first match ended before the second looked"
    assert code == 1, second.output()[-3000:]
    out = second.output()
    assert "another psp_ros match, or another publisher of the world state such as a bag " \
           "replay, is running in ROS_DOMAIN_ID" in out
    # refused before any of its nodes could answer
    assert "a node publishes /psp/world_state; nothing was started" in out
    assert "Traceback" not in out
    assert not second_dir.exists()  # and no empty run folder left behind

    # The first match never stopped for the newcomer, and its result is unchanged: the
    # newcomer sent it nothing (its players would otherwise answer the first match's
    # world states, racing its own players).
    first.proc.send_signal(signal.SIGINT)
    assert first.wait(timeout=60) == 128 + signal.SIGINT, first.output()[-3000:]
    summary = read_summary(first_dir)
    assert summary["time_over"] is False and summary["cycles"] > 0
    assert summary["misses"]["total"] == 0
    assert {k: v for k, v in summary["dropped"].items() if v} == {}
    match = Match("non-planning", "opp_a", load_sim_config(), 1)
    match.run(summary["cycles"])
    assert compared(summary) == compared(headless_summary(match))


@pytest.mark.ros
def test_a_referee_under_another_name_also_holds_the_domain(launch: Callable,
                                                            spawn: Callable) -> None:
    """The check is for a publisher of the world state, not for a node named referee:
    a renamed referee (or a bag replay) would race the new match's referee."""
    other = spawn("ref2", python_module("psp_ros.ros.referee_node", "--ros-args",
                                        "-r", "__node:=ref2", "-p", "startup_timeout:=120.0"))
    wait_for(lambda: "lockstep match" in other.output(), 60, what="the renamed referee")
    second, run_dir = launch("second", max_cycles=100)
    assert second.wait(timeout=90) == 1, second.output()[-3000:]
    assert "a node publishes /psp/world_state; nothing was started" in second.output()
    assert not (run_dir / "referee.log").exists()


ROS_PEER = str(Path(__file__).parents[1] / "ros" / "ros_peer.py")


@pytest.mark.ros
def test_a_referee_says_when_another_node_publishes_the_world_state(spawn: Callable) -> None:
    """A bag replayed into a running match's domain: its cycles reach the players, who
    answer the newest one; the referee cannot stop that, but says so in its log and on
    /diagnostics (world_state_publishers, level ERROR) instead of stalling unexplained."""
    spawn("bag", [sys.executable, ROS_PEER, "publish", "WorldState", "/psp/world_state",
                  "--linger", "60"])
    referee = spawn("referee", python_module(
        "psp_ros.ros.referee_node", "--ros-args", "-p", "startup_timeout:=120.0",
        "-p", "diagnostics_period:=0.2"))
    wait_for(lambda: "1 other publisher(s) of /psp/world_state" in referee.output(), 60,
             what="the referee's warning")
    assert "another referee or a bag replay in this ROS domain" in referee.output()


@pytest.mark.ros
def test_the_launcher_warns_once_when_a_world_state_publisher_joins_its_match(
        launch: Callable, spawn: Callable) -> None:
    match, run_dir = launch("match", max_cycles=0, players_per_process=11)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")
    # In its first seconds the launcher would take the newcomer for another match and
    # stop; it looks from before its referee starts, so this is past that.
    time.sleep(ANOTHER_MATCH_WINDOW_S + 1.0)
    spawn("bag", [sys.executable, ROS_PEER, "publish", "WorldState", "/psp/world_state",
                  "--linger", "60"])
    wait_for(lambda: "warning: 2 publishers of /psp/world_state" in match.output(), 60,
             what="the launcher's warning")
    time.sleep(3.5)  # three more /diagnostics that still report 2 publishers
    assert match.output().count("warning: 2 publishers of /psp/world_state") == 1
    assert match.proc.poll() is None  # a warning: the match is not stopped
