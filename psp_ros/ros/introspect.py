"""Inspecting any installed message type without ros2cli: import by name, to YAML.

``import_message_type("psp_ros_msgs/msg/WorldState")`` imports the generated class
(``importlib.import_module("psp_ros_msgs.msg").WorldState``), so the inspector works
for every type whose Python package is installed (common_interfaces, psp_ros_msgs).
``message_to_yaml`` prints a message the way ``ros2 topic echo`` does (fields in
declaration order, nested messages as mappings, arrays as lists).
"""

from __future__ import annotations

import array
import importlib
import sys
from typing import Any

import numpy as np
import yaml


def full_type_name(type_name: str) -> str:
    """``pkg/msg/Type`` as the graph spells it, for ``pkg/msg/Type`` or ``pkg/Type``;
    ValueError if it is neither."""
    parts = type_name.strip().split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"expected a message type like pkg/msg/Type, got {type_name!r}")
    return "/".join(parts)


def import_message_type(type_name: str) -> type:
    """The message class of ``pkg/msg/Type`` (or ``pkg/Type``); ValueError if unknown."""
    pkg, kind, name = full_type_name(type_name).split("/")
    try:
        module = importlib.import_module(f"{pkg}.{kind}")
        cls = getattr(module, name)
    except (ImportError, AttributeError):
        raise ValueError(f"message type {type_name!r} is not installed") from None
    if not hasattr(cls, "get_fields_and_field_types"):
        raise ValueError(f"{type_name!r} is not a message type")
    return cls


def message_to_dict(msg: Any, no_arr: bool = False) -> dict[str, Any]:
    """Every field of ``msg`` in declaration order, recursively, as plain Python values.

    With ``no_arr``, arrays and sequences are shown as ``'<array type: ..., length: N>'``
    like ``ros2 topic echo --no-arr``.
    """
    out: dict[str, Any] = {}
    for name, type_text in msg.get_fields_and_field_types().items():
        value = getattr(msg, name)
        if no_arr and _is_array(value):
            out[name] = f"<array type: {type_text}, length: {len(value)}>"
        else:
            out[name] = _plain(value, no_arr)
    return out


def _is_array(value: Any) -> bool:
    return isinstance(value, list | tuple | array.array | np.ndarray)


def _plain(value: Any, no_arr: bool) -> Any:
    if hasattr(value, "get_fields_and_field_types"):
        return message_to_dict(value, no_arr)
    if isinstance(value, array.array | np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [_plain(v, no_arr) for v in value]
    if isinstance(value, bytes):  # a ``byte`` field is a bytes object of length 1
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, np.generic):
        return value.item()
    return value


def message_to_yaml(msg: Any, no_arr: bool = False) -> str:
    """``msg`` as block-style YAML, as ``ros2 topic echo`` prints it (without the ``---``)."""
    return yaml.safe_dump(message_to_dict(msg, no_arr), sort_keys=False, allow_unicode=True,
                          width=sys.maxsize, default_flow_style=False)
