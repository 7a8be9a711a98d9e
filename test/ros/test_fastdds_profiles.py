"""config/dds/fastdds_profiles.xml: fast loss recovery on exactly the lockstep topics.

Every psp_ros process loads the file through FASTDDS_DEFAULT_PROFILES_FILE
(``psp_ros.ros.transport.use_default_transport``, unless the user set the variable or
discovery stays on localhost),
and rmw_fastrtps applies a profile named after the ROS topic before the code's QoS. A
topic renamed in psp_ros/ros/topics.py and not here would silently lose its profile, and
a file Fast DDS cannot parse would lose them all: these tests catch both.
"""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from psp_ros.ros import topics
from psp_ros.ros.topics import qualified as Q
from psp_ros.ros.transport import PROFILES_ENV, profiles_file, use_default_transport

NS = {"f": "http://www.eprosima.com"}
LOCKSTEP_TOPICS_RELATIVE = {topics.WORLD_STATE, topics.RIGHT_COMMAND,
                            *(topics.player_command(u) for u in range(1, 12))}
LOCKSTEP_TOPICS = {Q(t) for t in LOCKSTEP_TOPICS_RELATIVE}  # in the default namespace


def _ns(duration: ET.Element | None) -> int:
    assert duration is not None
    return int(duration.findtext("f:sec", namespaces=NS)) * 10**9 + \
        int(duration.findtext("f:nanosec", namespaces=NS))


def test_the_file_is_found_and_set_unless_the_user_set_one(tmp_path: Path) -> None:
    path = profiles_file()
    assert path is not None and path.name == "fastdds_profiles.xml"
    env: dict[str, str] = {}
    use_default_transport(env)
    assert env[PROFILES_ENV] == str(path)
    own = {PROFILES_ENV: str(tmp_path / "mine.xml")}
    use_default_transport(own)
    assert own[PROFILES_ENV] == str(tmp_path / "mine.xml")
    subnet = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    use_default_transport(subnet)
    assert subnet[PROFILES_ENV] == str(path)
    # on this host only nothing is lost, and the heartbeats would cost CPU
    local = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    use_default_transport(local)
    assert PROFILES_ENV not in local


def test_writers_and_readers_of_exactly_the_lockstep_topics() -> None:
    root = ET.parse(profiles_file()).getroot()
    writers = root.findall("f:profiles/f:data_writer", NS)
    readers = root.findall("f:profiles/f:data_reader", NS)
    assert {w.get("profile_name") for w in writers} == LOCKSTEP_TOPICS
    assert {r.get("profile_name") for r in readers} == LOCKSTEP_TOPICS
    assert len(writers) == len(readers) == len(LOCKSTEP_TOPICS)
    for w in writers:
        assert w.get("is_default_profile") is None  # the other topics keep Fast DDS's
        assert _ns(w.find("f:times/f:heartbeat_period", NS)) == 20_000_000
        assert _ns(w.find("f:times/f:nack_response_delay", NS)) == 0
        assert w.find("f:qos", NS) is None  # the code's QoS (psp_ros/ros/qos.py) decides
    for r in readers:
        assert _ns(r.find("f:times/f:heartbeat_response_delay", NS)) == 0
        assert r.find("f:qos", NS) is None


def test_fast_dds_parses_the_file() -> None:
    # Fast DDS reports a file it cannot parse on stderr (XMLPARSER Error), and goes on
    # without any of it.
    code = ("import rclpy; rclpy.init(); n = rclpy.create_node('profiles_check'); "
            "from std_msgs.msg import String; "
            "n.create_publisher(String, '/psp/world_state', 5); "
            "n.create_subscription(String, '/psp/right/command', lambda m: None, 5); "
            "print('created')")
    env = {**os.environ, PROFILES_ENV: str(profiles_file())}
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "created" in proc.stdout, proc.stderr
    assert "XMLPARSER" not in proc.stderr and "Error" not in proc.stderr, proc.stderr


def test_a_match_in_another_namespace_gets_the_profiles_of_its_own_topics() -> None:
    """The shipped file names /psp's topics; a match under /lab/m2 gets a copy naming
    /lab/m2's, with the same timings, and a launcher's children are pointed at it."""
    copy = profiles_file("/lab/m2")
    assert copy is not None and copy != profiles_file()
    root = ET.parse(copy).getroot()
    for kind in ("data_writer", "data_reader"):
        names = {e.get("profile_name") for e in root.findall(f"f:profiles/f:{kind}", NS)}
        assert names == {Q(t, "/lab/m2") for t in LOCKSTEP_TOPICS_RELATIVE}
    shipped = profiles_file().read_text()
    assert copy.read_text() == shipped.replace('profile_name="/psp/', 'profile_name="/lab/m2/')
    assert profiles_file("/lab/m2") == copy  # written once, found again
    env = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    use_default_transport(env, "/lab/m2")
    assert env[PROFILES_ENV] == str(copy)
