"""The bag recorder without a graph: topics, QoS, type definitions, what it writes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader

from psp_ros.experiments.match import Match
from psp_ros.ros import qos, topics
from psp_ros.ros.codec import WorldStateEncoder, player_command_to_serialized
from psp_ros.ros.introspect import import_message_type
from psp_ros.ros.qos import matching_qos
from psp_ros.ros.recorder import (
    READER_DEPTH,
    Recorder,
    interface_dirs,
    match_topics,
    typestore_for,
)
from psp_ros.ros.topics import qualified as Q
from psp_ros.sim.config import load_sim_config


class FakeNode:
    """What a Recorder uses of an rclpy node: raw subscriptions, kept to be fed."""

    def __init__(self) -> None:
        self.subs: dict[str, tuple[Any, QoSProfile]] = {}

    def create_subscription(self, _type: Any, topic: str, callback: Any, profile: QoSProfile,
                            raw: bool = False) -> str:
        assert raw  # bytes in, bytes out: nothing deserialised
        self.subs[topic] = (callback, profile)
        return topic

    def destroy_subscription(self, sub: str) -> None:
        self.subs.pop(sub)


def test_the_match_topics_are_every_topic_a_match_publishes(tmp_path: Path) -> None:
    listed = {name: (kind, profile) for name, kind, profile in match_topics()}
    want = {Q(topics.WORLD_STATE), topics.CLOCK, Q(topics.RIGHT_COMMAND), topics.DIAGNOSTICS,
            Q(topics.MARKERS), Q(topics.SWAP_REQUEST), Q(topics.SWAP_RESULT),
            *(Q(topics.player_command(u)) for u in range(1, 12)),
            *(Q(topics.player_status(u)) for u in range(1, 12))}
    assert set(listed) == want
    for kind, _ in listed.values():
        import_message_type(kind)  # installed
    # The writers' QoS: a latched status is read latched, the best-effort clock best
    # effort (a reliable reader would match no clock writer); the reader's queue is deep.
    assert listed[Q(topics.player_status(3))][1] == qos.STATUS_QOS
    assert listed[topics.CLOCK][1] == qos.CLOCK_QOS
    assert listed[Q(topics.WORLD_STATE)][1] == qos.WORLD_STATE_PUB_QOS
    assert listed[Q(topics.player_command(2))][1] == qos.COMMAND_PUB_QOS
    node = FakeNode()
    recorder = Recorder(node, tmp_path / "bag")
    recorder.add(Q(topics.player_status(3)), *listed[Q(topics.player_status(3))])
    (_, reading), = node.subs.values()
    assert (reading.durability, reading.depth) == (DurabilityPolicy.TRANSIENT_LOCAL,
                                                   READER_DEPTH)
    recorder.close()


def test_type_definitions_hash_as_the_installed_interfaces_do() -> None:
    """The bag names each topic's type with its RIHS01 hash; rosbags works it out from
    the .msg files, rosidl wrote its own into the installed .json: they must agree, or
    ros2 bag play would refuse the topics."""
    kinds = sorted({kind for _, kind, _ in match_topics()})
    store = typestore_for(kinds)
    for kind in kinds:
        pkg, _, name = kind.split("/")
        described = next(d / pkg / "msg" / f"{name}.json" for d in interface_dirs()
                         if (d / pkg / "msg" / f"{name}.json").is_file())
        hashes = json.loads(described.read_text())["type_hashes"]
        installed = next(h["hash_string"] for h in hashes if h["type_name"] == kind)
        assert store.hash_rihs01(kind) == installed, kind


def publishers(*profiles: QoSProfile) -> list[Any]:
    return [SimpleNamespace(qos_profile=p) for p in profiles]


def test_a_discovered_topic_is_read_the_way_its_publishers_write() -> None:
    reliable, latched = qos.DIAGNOSTICS_QOS, qos.STATUS_QOS
    best_effort = qos.CLOCK_QOS
    both = matching_qos(publishers(reliable, latched))
    assert (both.reliability, both.durability) == (ReliabilityPolicy.RELIABLE,
                                                   DurabilityPolicy.VOLATILE)
    one_latched = matching_qos(publishers(latched, latched))
    assert one_latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = matching_qos(publishers(reliable, best_effort))
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.depth == both.depth == 10  # discovery gives no depth: the ROS default


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_what_arrives_is_written_as_it_came(tmp_path: Path, storage: str) -> None:
    cfg = load_sim_config()
    match = Match("non-planning", "opp_a", cfg, 2)
    states = [match.state] + [match.step().copy() for _ in range(30)]
    encoder = WorldStateEncoder()
    node = FakeNode()
    recorder = Recorder(node, tmp_path / "bag", storage, sim_time=True)
    for name, kind, profile in match_topics():
        recorder.add(name, kind, profile)
    on_state = node.subs[Q(topics.WORLD_STATE)][0]
    on_command = node.subs[Q(topics.player_command(7))][0]
    sent = []
    for s in states:
        if s.cycle == 12:
            continue  # one the recorder never got
        sent.append(s.cycle)
        on_state(bytes(encoder.encode(s)))
        on_command(player_command_to_serialized(s.cycle, 0, 7, 1, 50.0, 0.25))
    on_state(bytes(encoder.encode(states[5])))  # a republished cycle: recorded again
    on_state(b"\x00\x01\x00\x00garbage")  # what was on the wire, even undecodable
    recorder.close()
    assert node.subs == {}
    assert recorder.missing_cycles() == 1 and recorder.bad_world_states == 1
    text = recorder.summary()
    assert f"bag: {tmp_path / 'bag'} ({storage}), {2 * len(sent) + 2} messages" in text
    assert "world states of cycles 0..30: 1 cycles missing (the recorder fell behind)" in text
    assert "commands on 1 topics, from cycle 0: 1 missing on 1 topics" in text

    store = typestore_for(["psp_ros_msgs/msg/WorldState"])
    with Reader(tmp_path / "bag") as reader:  # (what ros2 bag play would publish with, too)
        counts = {c.topic: c.msgcount for c in reader.connections}
        offered = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert counts[Q(topics.WORLD_STATE)] == len(sent) + 2
        assert counts[Q(topics.player_command(7))] == len(sent)
        assert counts[Q(topics.MARKERS)] == 0  # every match topic has its connection
        got = [(c.topic, t, raw) for c, t, raw in reader.messages()]
    # What ros2 bag play publishes each topic with: the statuses latched, as they were.
    (status,) = offered[Q(topics.player_status(4))]
    (world,) = offered[Q(topics.WORLD_STATE)]
    (clock,) = offered[topics.CLOCK]
    assert (status.durability.name, status.reliability.name, status.depth) == (
        "TRANSIENT_LOCAL", "RELIABLE", 1)
    assert (world.durability.name, world.reliability.name, world.depth) == (
        "VOLATILE", "RELIABLE", qos.WRITER_DEPTH)
    assert clock.reliability.name == "BEST_EFFORT"
    states_in = [(t, raw) for topic, t, raw in got if topic == Q(topics.WORLD_STATE)]
    assert [raw for _, raw in states_in].count(b"\x00\x01\x00\x00garbage") == 1
    by_cycle = {s.cycle: s for s in states}
    cycles = []
    for t, raw in states_in:
        if raw == b"\x00\x01\x00\x00garbage":
            assert t == 5 * 100_000_000  # stamped with the newest world state's time
            continue
        msg = store.deserialize_cdr(raw, "psp_ros_msgs/msg/WorldState")
        cycles.append(msg.cycle)
        s = by_cycle[msg.cycle]
        assert t == msg.cycle * 100_000_000  # --sim-time: the cycle's simulated time
        assert (msg.ball.x, msg.ball.y) == tuple(s.ball_pos.tolist())
        xy = np.array([(p.x, p.y) for p in msg.players])
        assert np.array_equal(xy, s.pos)
    assert sorted(cycles) == sorted([*sent, 5])
    commands = [store.deserialize_cdr(raw, "psp_ros_msgs/msg/PlayerCommand")
                for topic, _, raw in got if topic == Q(topics.player_command(7))]
    assert [c.cycle for c in commands] == sent
    assert {(c.unum, c.kind, c.power, c.direction) for c in commands} == {(7, 1, 50.0, 0.25)}


def psp_ros(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "psp_ros.cli.main", *args],
                          capture_output=True, text=True, timeout=120)


def test_mistakes_get_one_line_and_no_bag(tmp_path: Path) -> None:
    (tmp_path / "old").mkdir()
    taken = psp_ros("bag", "record", "-o", str(tmp_path / "old"))
    assert taken.returncode == 2
    assert taken.stderr == (f"psp-ros bag record: error: {tmp_path / 'old'} already exists: "
                            f"give another -o (a bag is never written over or added to)\n")
    both = psp_ros("bag", "record", "-a", "/psp/world_state", "-o", str(tmp_path / "new"))
    assert both.returncode == 2 and "give topics or -a, not both" in both.stderr
    nowhere = psp_ros("bag", "record", "-o", str(tmp_path / "no" / "bag"))
    assert nowhere.returncode == 2 and "(create it first)" in nowhere.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]
    for path, why in ((tmp_path / "old", "no metadata.yaml in it"),
                      (tmp_path / "gone", "no such folder")):
        info = psp_ros("bag", "info", str(path))
        assert info.returncode == 2
        assert info.stderr == f"psp-ros bag info: error: {path} is not a rosbag2 folder ({why})\n"
    (tmp_path / "old" / "metadata.yaml").write_text("garbage\n")  # not a bag's metadata
    info = psp_ros("bag", "info", str(tmp_path / "old"))
    assert info.returncode == 2 and info.stderr.endswith(
        "is damaged or unfinished (a recorder that was killed leaves no readable bag): its "
        "metadata.yaml holds no rosbag2_bagfile_information\n"), info.stderr


def test_it_says_what_of_cycle_0_it_has_until_the_match_is_on(tmp_path: Path) -> None:
    """What a referee with wait_for_recorder waits on before kick-off."""
    from psp_ros.ros.codec import team_commands_to_serialized
    from psp_ros.sim.state import Commands

    match = Match("idle", "idle", load_sim_config(), 1)
    encoder = WorldStateEncoder()
    node = FakeNode()
    recorder = Recorder(node, tmp_path / "bag")
    for name, kind, profile in match_topics():
        recorder.add(name, kind, profile)
    feed = {topic: callback for topic, (callback, _) in node.subs.items()}
    assert recorder.startup_report() == ""
    feed[Q(topics.player_command(7))](player_command_to_serialized(0, 0, 7, 0, 0.0, 0.0))
    feed[Q(topics.player_command(3))](player_command_to_serialized(4, 0, 3, 0, 0.0, 0.0))
    feed[Q(topics.player_command(5))](b"\x00\x01\x00\x00junk")  # not a command: nothing
    feed[Q(topics.WORLD_STATE)](bytes(encoder.encode(match.state)))
    assert recorder.startup_report() == "7 world_state"
    feed[Q(topics.RIGHT_COMMAND)](team_commands_to_serialized(0, 1, Commands.idle()))
    assert recorder.startup_report() == "7 opponent world_state"
    match.step()
    feed[Q(topics.WORLD_STATE)](bytes(encoder.encode(match.state)))  # cycle 1: the match is on
    assert recorder.startup_report() is None
    recorder.close()
