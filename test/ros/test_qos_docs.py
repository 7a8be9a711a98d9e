"""docs/ros.md's topic table states the QoS the nodes use (``psp_ros.ros.qos``).

A user sets up a subscriber (``ros2 topic echo --qos-...``, a recorder, their own node)
from that table; a profile changed in the code and not in the table would leave them
with a reader that never matches, or one that misses the latched status.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from psp_ros.ros import qos, topics
from psp_ros.ros.topics import qualified as Q

DOC = Path(__file__).resolve().parents[2] / "docs" / "ros.md"

# What each topic's subscribers use (the writers of the lockstep topics keep more,
# which the sentence under the table says).
PROFILES = {
    Q(topics.WORLD_STATE): qos.WORLD_STATE_QOS,
    Q(topics.player_command(1)).replace("_1", "_N"): qos.COMMAND_QOS,
    Q(topics.RIGHT_COMMAND): qos.COMMAND_QOS,
    Q(topics.player_status(1)).replace("_1", "_N"): qos.STATUS_QOS,
    topics.CLOCK: qos.CLOCK_QOS,
    topics.DIAGNOSTICS: qos.DIAGNOSTICS_QOS,
    Q(topics.MARKERS): qos.MARKERS_QOS,
}


def described(profile: QoSProfile) -> str:
    """A profile in the table's words, e.g. ``reliable, volatile, keep last 5``."""
    reliability = {ReliabilityPolicy.RELIABLE: "reliable",
                   ReliabilityPolicy.BEST_EFFORT: "best effort"}[profile.reliability]
    durability = {DurabilityPolicy.VOLATILE: "volatile",
                  DurabilityPolicy.TRANSIENT_LOCAL: "transient local"}[profile.durability]
    assert profile.history is HistoryPolicy.KEEP_LAST
    return f"{reliability}, {durability}, keep last {profile.depth}"


def doc_rows() -> dict[str, list[str]]:
    """The topic table under 'Topics': topic -> its cells."""
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index("## Topics"):]
    rows = {}
    for line in section.splitlines():
        if not line.startswith("| `/"):
            if rows:
                break
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0].strip("`")] = cells
    return rows


def test_the_table_has_a_qos_column_and_every_topic() -> None:
    text = DOC.read_text(encoding="utf-8")
    assert "| topic | type | from | QoS | rate |" in text
    assert set(doc_rows()) == set(PROFILES)


@pytest.mark.parametrize("topic", sorted(PROFILES))
def test_each_topic_s_qos_is_the_code_s(topic: str) -> None:
    assert doc_rows()[topic][3] == described(PROFILES[topic])


def test_the_writers_depth_is_the_one_the_table_gives() -> None:
    assert qos.WORLD_STATE_PUB_QOS.depth == qos.COMMAND_PUB_QOS.depth == qos.WRITER_DEPTH
    assert f"lockstep writers keep {qos.WRITER_DEPTH} samples" in \
        " ".join(DOC.read_text(encoding="utf-8").split())
