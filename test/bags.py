"""Small bags for the tests of bag play and bag render, written with rosbags as the
recorder writes them: a headless match's world states and clock, stamped with each
cycle's simulated time (0.1 s a cycle), with the match topics' writer QoS."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from psp_ros.experiments.match import Match
from psp_ros.ros import qos, topics
from psp_ros.ros.codec import WorldStateEncoder, clock_to_serialized
from psp_ros.ros.recorder import offered_qos, typestore_for
from psp_ros.sim.config import load_sim_config

STEP_NS = 100_000_000  # a cycle


def match_states(cycles: int, seed: int = 2) -> list[Any]:
    """The states of cycles 0..cycles of a headless non-planning v opp_a match."""
    match = Match("non-planning", "opp_a", load_sim_config(), seed)
    return [match.state.copy()] + [match.step().copy() for _ in range(cycles)]


def write_bag(path: Path, states: list[Any], namespace: str = topics.NAMESPACE,
              world_state: bool = True, clock: bool = True,
              empty_topics: tuple[str, ...] = ()) -> dict[str, list[bytes]]:
    """A bag at ``path`` of ``states`` (their world states and clock, each at its
    cycle's time); ``empty_topics``: String topics with a connection and no message.
    Returns the bytes written, per topic, in order."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = typestore_for(["psp_ros_msgs/msg/WorldState"])
    written: dict[str, list[bytes]] = {}
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        conns = {}
        if world_state:
            conns["ws"] = writer.add_connection(
                topics.qualified(topics.WORLD_STATE, namespace), "psp_ros_msgs/msg/WorldState",
                typestore=store, serialization_format="cdr",
                offered_qos_profiles=[offered_qos(qos.WORLD_STATE_PUB_QOS)])
        if clock:
            conns["clock"] = writer.add_connection(
                topics.clock_topic(namespace), "rosgraph_msgs/msg/Clock", typestore=store,
                serialization_format="cdr", offered_qos_profiles=[offered_qos(qos.CLOCK_QOS)])
        for name in empty_topics:
            writer.add_connection(name, "std_msgs/msg/String", typestore=store,
                                  serialization_format="cdr",
                                  offered_qos_profiles=[offered_qos(qos.CONTROL_QOS)])
        encoder = WorldStateEncoder()
        for s in states:
            for key, data in (("ws", encoder.encode(s) if world_state else b""),
                              ("clock", clock_to_serialized(s.cycle))):
                if key in conns:
                    writer.write(conns[key], s.cycle * STEP_NS, data)
                    written.setdefault(conns[key].topic, []).append(bytes(data))
    finally:
        writer.close()
    return written
