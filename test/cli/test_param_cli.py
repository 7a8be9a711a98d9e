"""``psp-ros param``'s pieces that need no graph: names, the dump, the description."""

from __future__ import annotations

import pytest
import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from psp_ros.cli.param import describe_text, dump_yaml
from psp_ros.cli.topic import GraphError, resolve_node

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
