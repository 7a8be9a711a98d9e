"""Declaring node parameters with a default, a descriptor and a range, checked at start-up.

Every node's parameters are a record of psp_ros.ros.node_params (no ROS there: the
launcher reads the same ranges and defaults), and the node calls ``declare_all`` with
the record's ``ParamSpec`` list: each is declared with a ``ParameterDescriptor``
(description, IntegerRange or FloatingPointRange, the allowed choices of a string in
``additional_constraints``), so rclpy itself refuses an out-of-range value from ``-p``
or ``--params-file``, and ``declare_all`` turns every refusal into one
``NodeConfigError`` line that the node's ``main`` prints before exiting with code 2.
A whole number given for a decimal parameter (``-p lockstep_timeout:=5``) is taken as
that number, and a parameter the node does not have (a misspelt name) is refused with
the list of those it has: rclpy would ignore it and the node would run with the
default. Every parameter is read-only once declared: the nodes read them at start-up
only.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypeVar

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from psp_ros.ros.node_params import NodeConfigError, NodeParams, ParamSpec

__all__ = ["NodeConfigError", "ParamSpec", "declare_all", "descriptor"]


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """The rclpy descriptor of ``spec``: description, range, choices; read-only."""
    # read_only: a node reads its parameters once, at start-up; a set at run time
    # (ros2 param set) would be acknowledged and change nothing, so rclpy refuses it.
    d = ParameterDescriptor(description=spec.description, read_only=True)
    if spec.range is not None:
        lo, hi = spec.range
        if isinstance(spec.default, bool):
            raise TypeError(f"{spec.name}: a bool parameter has no range")
        if isinstance(spec.default, int):
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    choices = spec.choice_list()
    if choices:
        d.additional_constraints = "one of: " + ", ".join(choices)
    return d


def declare_all(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return their values; NodeConfigError if one is bad."""
    values: dict[str, Any] = {}
    overrides = node._parameter_overrides  # rclpy keeps no public view of these
    for spec in specs:
        given = overrides.get(spec.name)
        if (isinstance(spec.default, float) and given is not None
                and given.type_ is Parameter.Type.INTEGER):
            overrides[spec.name] = Parameter(spec.name, Parameter.Type.DOUBLE,
                                             float(given.value))
        try:
            param = node.declare_parameter(spec.name, spec.default, descriptor(spec))
        except InvalidParameterTypeException:
            given = node._parameter_overrides.get(spec.name)
            shown = f" {given.value!r} ({given.type_.name.lower()})" if given is not None else ""
            raise NodeConfigError(
                f"parameter {spec.name}: expected {_type_name(spec.default)}, got{shown}"
            ) from None
        except InvalidParameterValueException as exc:
            given = node._parameter_overrides.get(spec.name)
            raise NodeConfigError(f"parameter {spec.name}: "
                                  f"{_range_text(spec, exc, given)}") from None
        except ParameterException as exc:
            raise NodeConfigError(f"parameter {spec.name}: {exc}") from None
        value = param.value
        if isinstance(spec.default, list | tuple):
            value = [] if value is None else list(value)  # [] has no type: rclpy gives None
        spec.validate(value)
        values[spec.name] = value
    unknown = sorted(name for name in overrides
                     if name not in node._parameters and not name.startswith("qos_overrides."))
    if unknown:
        raise NodeConfigError(
            f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} for "
            f"node {node.get_name()}; its parameters: {', '.join(s.name for s in specs)}")
    return values


R = TypeVar("R", bound=NodeParams)


def declare_record(node: Node, record: type[R]) -> R:
    """Declare the parameters of ``record`` (a node's NodeParams) on ``node``; their
    values as that typed record. NodeConfigError if one is bad."""
    return record(**declare_all(node, record.specs()))


def _type_name(default: Any) -> str:
    if isinstance(default, bool):
        return "a bool (true/false)"
    if isinstance(default, int):
        return "an integer"
    if isinstance(default, float):
        return "a number"
    if isinstance(default, str):
        return "a string"
    if isinstance(default, list | tuple):
        return "a list"
    return type(default).__name__


def _range_text(spec: ParamSpec, exc: Exception, given: Any) -> str:
    if spec.range is not None:
        lo, hi = spec.range
        value = f"{given.value!r} is" if given is not None else "value"
        return f"{value} out of range [{lo}, {hi}]"
    return str(exc)

