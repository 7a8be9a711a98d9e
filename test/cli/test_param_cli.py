"""``psp-ros param``'s pieces that need no graph: names, the dump, the description."""

from __future__ import annotations

import pytest
import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from psp_ros.cli.param import describe_text, dump_yaml
from psp_ros.cli.topic import GraphError, matches_on_graph, matches_text, resolve_node

RUNNING = ["/psp/launcher", "/psp/player_1", "/psp/referee", "/talker"]


def test_a_bare_name_is_the_root_node_else_the_match_node() -> None:
    assert resolve_node("referee", RUNNING) == "/psp/referee"
    assert resolve_node("talker", RUNNING) == "/talker"
    assert resolve_node("/psp/player_1", RUNNING) == "/psp/player_1"
    with pytest.raises(GraphError, match=r"no node /psp/refere on the graph\. Did you mean "
                                         r"/psp/referee\? Running: /psp/launcher, "):
        resolve_node("refere", RUNNING)
    with pytest.raises(GraphError, match="no node /referee on the graph"):
        resolve_node("/referee", RUNNING)  # a full name is taken as given


def test_a_namespace_given_decides_where_a_bare_name_is_looked_up() -> None:
    running = [*RUNNING, "/m2/launcher", "/m2/referee", "/m2/player_1"]
    assert resolve_node("referee", running, "/m2") == "/m2/referee"
    assert resolve_node("referee", running) == "/psp/referee"  # the default match
    assert resolve_node("talker", running, "/") == "/talker"
    assert resolve_node("/psp/referee", running, "/m2") == "/psp/referee"  # full: as given
    # A namespace without a match: the error names the matches that are there.
    with pytest.raises(GraphError, match=r"no node /m3/referee on the graph\..* No match "
                                         r"runs under /m3; matches on the graph: /m2, /psp "
                                         r"\(pick one with --namespace\)"):
        resolve_node("referee", running, "/m3")
    with pytest.raises(GraphError) as err:  # the match is there, the node is not
        resolve_node("player_9", running, "/m2")
    assert "No match runs" not in str(err.value)


def test_matches_on_the_graph_are_the_namespaces_of_their_referees() -> None:
    running = ["/psp/referee", "/lab/m2/referee", "/lab/m2/player_1", "/referee_x", "/x"]
    assert matches_on_graph(running) == ["/lab/m2", "/psp"]
    assert matches_text(running, "/psp") == ""
    assert matches_text(["/talker"], "/m2") == ""  # no match at all: the graph advice says it
    assert "/lab/m2, /psp" in matches_text(running, "/m9")


def test_a_dump_is_a_params_file_with_dotted_names_nested() -> None:
    text = dump_yaml("/psp/referee", {"mode": "lockstep", "qos.depth": 10, "qos.keep": "last",
                                      "left_unums": [1, 2]})
    assert yaml.safe_load(text) == {"/psp/referee": {"ros__parameters": {
        "left_unums": [1, 2], "mode": "lockstep", "qos": {"depth": 10, "keep": "last"}}}}
    assert text.startswith("/psp/referee:\n  ros__parameters:\n    left_unums:\n")


def test_a_description_is_ros2_param_describes() -> None:
    d = ParameterDescriptor(type=2, description="uniform number", read_only=True,
                            integer_range=[IntegerRange(from_value=1, to_value=11, step=1)])
    assert describe_text("unum", d).splitlines() == [
        "Parameter name: unum", "  Type: integer", "  Description: uniform number",
        "  Constraints:", "    Read only: true", "    Min value: 1", "    Max value: 11",
        "    Step: 1"]
    d = ParameterDescriptor(type=3, floating_point_range=[
        FloatingPointRange(from_value=0.001, to_value=600.0)],
        additional_constraints="seconds")
    assert describe_text("t", d).splitlines()[-3:] == [
        "    Min value: 0.001", "    Max value: 600.0", "    Additional constraints: seconds"]
