"""The example SROS2 policy (config/security/psp_policy.xml) allows each node of a match
exactly the topics it creates: built in process, the referee, a player and the
opponent are compared with their profiles, and every topic the policy names is one of
the graph's (psp_ros/ros/topics.py)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator

import pytest
from rclpy.parameter import Parameter

from psp_ros.config import config_dir
from psp_ros.ros import topics
from psp_ros.ros.topics import qualified as Q

POLICY = config_dir() / "security" / "psp_policy.xml"
COMMON = {"/rosout", "/parameter_events"}  # sros2's common node profile allows these


def profiles() -> dict[str, dict[str, set[str]]]:
    """node -> {"publish": topics, "subscribe": topics}, from the policy file."""
    out: dict[str, dict[str, set[str]]] = {}
    root = ET.parse(POLICY).getroot()
    assert root.tag == "policy" and root.get("version") == "0.2.0"
    for enclave in root.iter("enclave"):
        for profile in enclave.iter("profile"):
            assert profile.get("ns") == topics.NAMESPACE
            node = profile.get("node")
            assert enclave.get("path") == f"{topics.NAMESPACE}/{node}"  # one node each
            rights = out.setdefault(node, {"publish": set(), "subscribe": set()})
            for group in profile.iter("topics"):
                for kind in ("publish", "subscribe"):
                    if group.get(kind) == "ALLOW":
                        rights[kind] |= {t.text for t in group.iter("topic")}
    return out


def created(node) -> dict[str, set[str]]:
    return {"publish": {p.topic_name for p in node.publishers} - COMMON,
            "subscribe": {s.topic_name for s in node.subscriptions} - COMMON}


def graph_topics() -> set[str]:
    names = {Q(topics.WORLD_STATE), topics.CLOCK, Q(topics.RIGHT_COMMAND), topics.DIAGNOSTICS,
             Q(topics.MARKERS), Q(topics.SWAP_REQUEST), Q(topics.SWAP_RESULT),
             Q(topics.RECORDER_STARTUP), Q(topics.OPPONENT_EXPECTED)}
    for unum in range(1, 12):
        names |= {Q(topics.player_command(unum)), Q(topics.player_status(unum))}
    return names


@pytest.fixture
def nodes(context) -> Iterator[dict[str, object]]:
    from psp_ros.ros.opponent_node import OpponentNode
    from psp_ros.ros.player_node import PlayerNode
    from psp_ros.ros.referee_node import RefereeNode

    built = {
        # With markers and a recorder to wait for: every endpoint the referee can have.
        "referee": RefereeNode(context=context, parameter_overrides=[
            Parameter("markers_period", value=0.1), Parameter("wait_for_recorder",
                                                              value="any")]),
        "player_7": PlayerNode(context=context, unum=7, parameter_overrides=[
            Parameter("team", value="psp")]),
        "opponent": OpponentNode(context=context),
    }
    try:
        yield built
    finally:
        for node in built.values():
            node.destroy_node()


@pytest.mark.ros
def test_each_match_node_is_allowed_exactly_the_topics_it_creates(nodes) -> None:
    policy = profiles()
    for name, node in nodes.items():
        assert policy[name] == created(node), name


def test_the_policy_names_every_player_and_only_topics_of_the_graph() -> None:
    policy = profiles()
    assert {f"player_{u}" for u in range(1, 12)} | {"referee", "opponent", "launcher"} \
        == set(policy)
    for unum in range(1, 12):
        assert policy[f"player_{unum}"] == {
            "publish": {Q(topics.player_command(unum)), Q(topics.player_status(unum))},
            "subscribe": {Q(topics.WORLD_STATE)}}
    named = set().union(*(r["publish"] | r["subscribe"] for r in policy.values()))
    assert named <= graph_topics(), named - graph_topics()
    # Only the referee may publish the world state, only player N its command topic.
    for topic in (Q(topics.WORLD_STATE), Q(topics.RIGHT_COMMAND), Q(topics.player_command(3))):
        assert len([n for n, r in policy.items() if topic in r["publish"]]) == 1, topic
