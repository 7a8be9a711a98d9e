"""A node's checkpoint files (psp_ros.ros.checkpoints), without ROS."""

from __future__ import annotations

import signal

import pytest

from psp_ros.ros.checkpoints import CRASH_ENV, CheckpointError, CheckpointStore, crash_due, due


def test_due_every_period_from_cycle_0():
    assert [c for c in range(0, 1201) if due(c, 500)] == [0, 500, 1000]
    assert not due(500, 0)


def test_save_load_latest_and_keep(tmp_path):
    store = CheckpointStore(tmp_path / "ck", "/psp/player_3", "player 3 seed 1", keep=2)
    for cycle in (0, 500, 1000):
        store.save(cycle, f"state {cycle}".encode())
    assert store.cycles() == [500, 1000]  # the oldest beyond keep removed
    assert store.latest().payload == b"state 1000"
    assert store.latest(at_most=999).cycle == 500
    assert store.latest(at_most=100) is None
    assert store.load(500).path.name == "psp_player_3.500.ckpt"
    assert not list((tmp_path / "ck").glob("*.tmp"))


def test_a_checkpoint_of_another_configuration_is_refused(tmp_path):
    CheckpointStore(tmp_path, "opponent", "team opp_a").save(500, b"x")
    other = CheckpointStore(tmp_path, "opponent", "team opp_b")
    with pytest.raises(CheckpointError, match=r"is of another configuration .*team opp_a.*"
                                              r"start with a new checkpoint folder"):
        other.latest()


def test_a_damaged_or_missing_checkpoint_is_one_clear_error(tmp_path):
    store = CheckpointStore(tmp_path, "referee", "referee seed 1")
    with pytest.raises(CheckpointError, match=r"referee\.700\.ckpt"):
        store.load(700)
    store.path(700).write_bytes(b"garbage")
    with pytest.raises(CheckpointError, match="not a psp_ros checkpoint"):
        store.load(700)


def test_crash_due_fires_once_for_the_named_node_and_cycle(tmp_path):
    env = {CRASH_ENV: "player_3@640, referee@900, player_1@1300:stop"}
    assert crash_due("player_3", 639, tmp_path, env) is None
    assert crash_due("player_4", 640, tmp_path, env) is None
    assert crash_due("player_3", 640, tmp_path, env) == signal.SIGKILL
    assert crash_due("player_3", 640, tmp_path, env) is None  # the restarted node lives on
    assert crash_due("referee", 900, tmp_path, env) == signal.SIGKILL
    assert crash_due("player_1", 1300, tmp_path, env) == signal.SIGSTOP  # a hang
    assert crash_due("referee", 900, tmp_path, {}) is None
