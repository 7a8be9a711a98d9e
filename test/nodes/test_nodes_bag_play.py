"""``psp-ros bag play``: a recorded match played into another domain arrives as it was
recorded, byte for byte and in order on every topic; a world state is never played
where a match already publishes one; --namespace moves the match, --clock says the
bag's time."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from bags import STEP_NS, match_states, write_bag
from nodes_harness import python_module, wait_for
from ros_domains import reserve_domain_id
from rosbags.rosbag2 import Reader

from psp_ros.ros import qos, topics
from psp_ros.ros.introspect import import_message_type
from psp_ros.ros.playback import playback_qos
from psp_ros.ros.topics import qualified as Q

CYCLES = 300


class Receiver:
    """Raw subscriptions in domain ``domain``, each topic read as its recorded writers
    wrote it, with a queue deep enough to hold a whole recording."""

    def __init__(self, domain: int, wanted: dict[str, tuple[str, Any]]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("bag_play_receiver", context=self.context)
        self.got: dict[str, list[bytes]] = {name: [] for name in wanted}
        self._lock = threading.Lock()
        for name, (msgtype, profile) in wanted.items():
            reader_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100_000,
                                    reliability=profile.reliability,
                                    durability=DurabilityPolicy.VOLATILE)
            self.node.create_subscription(import_message_type(msgtype), name,
                                          lambda data, n=name: self._on(n, data),
                                          reader_qos, raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on(self, name: str, data: bytes) -> None:
        with self._lock:
            self.got[name].append(bytes(data))

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass

    def counts(self) -> dict[str, int]:
        with self._lock:
            return {name: len(v) for name, v in self.got.items()}

    def close(self) -> None:
        import rclpy

        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=10)
        self.node.destroy_node()


@contextmanager
def receiver(domain: int, wanted: dict[str, tuple[str, Any]]) -> Iterator[Receiver]:
    r = Receiver(domain, wanted)
    try:
        yield r
    finally:
        r.close()


def recorded(bag: Path) -> tuple[dict[str, list[bytes]], dict[str, tuple[str, Any]]]:
    """Every topic's messages in the bag, in order, and (type, writers' QoS) of each."""
    messages: dict[str, list[bytes]] = {}
    kinds = {}
    with Reader(bag) as reader:
        for c in reader.connections:
            messages.setdefault(c.topic, [])
            kinds[c.topic] = (c.msgtype, playback_qos(c.ext.offered_qos_profiles))
        for conn, _, raw in reader.messages():
            messages[conn.topic].append(bytes(raw))
    return messages, kinds


def in_domain(domain: int, *argv: str) -> list[str]:
    """``psp-ros ARGV`` run in ROS domain ``domain`` (not the test's)."""
    return ["env", f"ROS_DOMAIN_ID={domain}", *python_module("psp_ros.cli.main", *argv)]


def subsequence(part: list[bytes], whole: list[bytes]) -> bool:
    it = iter(whole)
    return all(any(x == y for y in it) for x in part)


@pytest.mark.ros
def test_a_recorded_match_plays_into_another_domain_as_recorded(
        launch: Callable, spawn: Callable) -> None:
    launcher, run_dir = launch(max_cycles=CYCLES, seed=3, players_per_process=11,
                               record=True)
    assert launcher.wait(timeout=180) == 0, launcher.output()[-3000:]
    bag = run_dir / "bag"
    messages, kinds = recorded(bag)
    assert len(messages[Q(topics.WORLD_STATE)]) > CYCLES  # cycle 0 more than once
    with reserve_domain_id() as other, receiver(other, kinds) as r:
        play = spawn("play", in_domain(other, "bag", "play", str(bag), "--rate", "0.5",
                                       "--wait-for-readers", "60"))
        assert play.wait(timeout=240) == 0, play.output()[-3000:]
        out = play.output()
        assert f"into ROS_DOMAIN_ID {other}, under /psp" in out, out
        total = sum(len(v) for v in messages.values())
        assert f"played {total} messages" in out, out
        # The player waited for its reliable readers' acknowledgements before it ended.
        reliable = [n for n, (_, p) in kinds.items()
                    if p.reliability == qos.WORLD_STATE_PUB_QOS.reliability]
        wait_for(lambda: all(r.counts()[n] >= len(messages[n]) for n in reliable),
                 timeout=60, interval=0.1, what="every reliable message")
        for name in reliable:
            assert r.got[name] == messages[name], name  # byte for byte, in order
        # The clock is best effort (as the referee writes it): what came, came in order.
        clock = r.got[topics.CLOCK]
        assert clock and subsequence(clock, messages[topics.CLOCK])


@pytest.mark.ros
def test_a_world_state_is_not_played_into_a_running_match(
        context: Any, spawn: Callable, tmp_path: Path, ros_env: dict[str, str]) -> None:
    import rclpy

    from psp_ros.ros.playback import WORLD_STATE_TYPE

    bag = tmp_path / "bag"
    states = match_states(40)
    written = write_bag(bag, states)
    # A referee of /psp in the test's domain: the bag must not race its world states.
    referee = rclpy.create_node("referee", namespace="/psp", context=context)
    try:
        referee.create_publisher(import_message_type(WORLD_STATE_TYPE), topics.WORLD_STATE,
                                 qos.WORLD_STATE_PUB_QOS)
        refused = spawn("refused", python_module("psp_ros.cli.main", "bag", "play",
                                                 str(bag)))
        assert refused.wait(timeout=60) == 1, refused.output()
        (line,) = [ln for ln in refused.output().splitlines() if "error" in ln]
        assert line.startswith("psp-ros bag play: error: a match's referee already "
                               "publishes /psp/world_state in ROS_DOMAIN_ID "
                               f"{ros_env['ROS_DOMAIN_ID']} (/psp/referee)"), line
        # Under a namespace of its own, beside that match; and with the bag's time.
        wanted = {"/replay/world_state": (WORLD_STATE_TYPE, qos.WORLD_STATE_PUB_QOS),
                  "/replay/clock": ("rosgraph_msgs/msg/Clock", qos.CLOCK_QOS),
                  topics.CLOCK: ("rosgraph_msgs/msg/Clock", qos.CLOCK_QOS)}
        with reserve_domain_id() as other, receiver(other, wanted) as r:
            play = spawn("play", in_domain(other, "bag", "play", str(bag), "--namespace",
                                           "/replay", "--clock", "--wait-for-readers", "60"))
            assert play.wait(timeout=120) == 0, play.output()
            assert "the match of /psp under /replay" in play.output()
            ws = written[Q(topics.WORLD_STATE)]
            wait_for(lambda: r.counts()["/replay/world_state"] >= len(ws), timeout=60,
                     interval=0.1, what="the world states")
            assert r.got["/replay/world_state"] == ws
            assert r.got[topics.CLOCK] == []  # the match's clock moved with it
            from rclpy.serialization import deserialize_message
            from rosgraph_msgs.msg import Clock

            # --clock: the bag's time as it played, instead of the recorded clock.
            said = [deserialize_message(b, Clock).clock for b in r.got["/replay/clock"]]
            stamps = [t.sec * 1_000_000_000 + t.nanosec for t in said]
            assert len(stamps) >= 10, stamps  # 4 s of bag at 40 Hz: about 160
            assert stamps == sorted(stamps)
            assert stamps[0] >= 0 and stamps[-1] <= states[-1].cycle * STEP_NS
            assert stamps[-1] - stamps[0] >= 2_000_000_000  # it ran through the bag
    finally:
        referee.destroy_node()


@pytest.mark.ros
def test_a_bag_without_world_states_plays_under_its_recorded_names(
        spawn: Callable, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    written = write_bag(bag, match_states(10), world_state=False)
    with receiver(int(os.environ["ROS_DOMAIN_ID"]),
                  {topics.CLOCK: ("rosgraph_msgs/msg/Clock", qos.CLOCK_QOS)}) as r:
        play = spawn("play", python_module("psp_ros.cli.main", "bag", "play", str(bag),
                                           "--wait-for-readers", "60"))
        assert play.wait(timeout=60) == 0, play.output()
        assert "playing 11 messages on 1 topic of" in play.output()
        assert "(no world state in this bag: every topic under its recorded name)" in \
            play.output()
        assert "played 11 messages" in play.output()
        wait_for(lambda: r.counts()[topics.CLOCK], timeout=30, what="the clock")
        assert subsequence(r.got[topics.CLOCK], written[topics.CLOCK])
