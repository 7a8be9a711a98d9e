"""declare_all: a whole number for a decimal parameter is that number; a parameter the
node does not have is refused, with the names it has; ROS_DOMAIN_ID is checked."""

from __future__ import annotations

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from psp_ros.ros.params import NodeConfigError, ParamSpec, declare_all
from psp_ros.ros.transport import domain_id_problem

SPECS = [ParamSpec("timeout", 1.5, "seconds", range=(0.1, 60.0)),
         ParamSpec("count", 3, "how many", range=(0, 10))]


def node_with(ctx: rclpy.Context, **overrides: object) -> Node:
    return Node("params_test", context=ctx, parameter_overrides=[
        Parameter(k, value=v) for k, v in overrides.items()])


@pytest.mark.ros
def test_a_whole_number_is_taken_for_a_decimal_parameter(context: rclpy.Context) -> None:
    node = node_with(context, timeout=5, count=4)
    values = declare_all(node, SPECS)
    assert values == {"timeout": 5.0, "count": 4}
    assert isinstance(values["timeout"], float)
    assert node.get_parameter("timeout").type_ is Parameter.Type.DOUBLE
    node.destroy_node()


@pytest.mark.ros
@pytest.mark.parametrize(("overrides", "message"), [
    ({"count": 2.5}, r"count: expected an integer, got 2.5"),  # still refused
    ({"timeout": 100}, r"timeout: 100.0 is out of range"),  # taken as 100.0, then checked
])
def test_refused_values(context: rclpy.Context, overrides: dict, message: str) -> None:
    node = node_with(context, **overrides)
    with pytest.raises(NodeConfigError, match=message):
        declare_all(node, SPECS)
    node.destroy_node()


@pytest.mark.ros
def test_an_unknown_parameter_is_refused_with_the_valid_names(context: rclpy.Context) -> None:
    node = node_with(context, timeuot=2.0)
    with pytest.raises(NodeConfigError) as err:
        declare_all(node, SPECS)
    assert str(err.value) == ("unknown parameter timeuot for node params_test; "
                              "its parameters: timeout, count")
    node.destroy_node()


@pytest.mark.parametrize(("value", "ok"), [
    ("", True), ("0", True), ("42", True), ("232", True), (" 7 ", True),
    ("233", False), ("abc", False), ("-1", False), ("4.5", False)])
def test_domain_id_problem(value: str, ok: bool) -> None:
    problem = domain_id_problem({"ROS_DOMAIN_ID": value})
    assert (problem is None) == ok
    if not ok:
        assert f"ROS_DOMAIN_ID={value.strip()!r}" in problem and "0..232" in problem


def test_domain_id_unset_is_fine() -> None:
    assert domain_id_problem({}) is None
