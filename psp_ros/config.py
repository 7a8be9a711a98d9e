"""Typed configuration: YAML mappings loaded into frozen dataclasses, checked up front.

Every config section of the project is a dataclass whose fields carry a one-line
docstring (as a comment above it) and whose ``__post_init__`` validates ranges.
``from_mapping`` turns a YAML mapping into one, rejecting unknown keys (with the
closest valid name) and values of the wrong type with a :class:`ConfigError` that
names the file and key, so a typo never silently falls back to a default.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import types
import typing
from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration value or file is wrong; the message says where and what to do."""


def did_you_mean(name: str, options: list[str]) -> str:
    """The hint ``" (did you mean 'x'?)"`` for the option closest to ``name``, or ""."""
    match = difflib.get_close_matches(name, options, n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""


def repeated(values: Sequence[Any]) -> list[Any]:
    """The values given more than once, sorted (seeds, names that must be distinct)."""
    return sorted({v for v in values if values.count(v) > 1})


def plural(n: int, word: str) -> str:
    """``1 seed``, ``2 seeds``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _coerce(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, found {value!r}")
        return from_mapping(hint, value, where)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        last: ConfigError | None = None
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                last = exc
        raise last or ConfigError(f"{where}: unexpected value {value!r}")
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{where}: expected a list, found {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where}: expected {len(args)} values, found {len(value)}")
        pairs = enumerate(zip(args, value, strict=True))
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (a, v) in pairs)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where}: expected a number, found {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number, found {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, found {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, found {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, found {value!r}")
        return value
    return value


def key_path(where: str, key: str) -> str:
    """How a message names ``key`` inside ``where``: ``match.yaml: seed`` for a file,
    ``physics.kick_power`` (``learning.step_size``) for a key of a key."""
    return f"{where}: {key}" if where.endswith((".yaml", ".yml")) else f"{where}.{key}"


def from_mapping(cls: type[T], data: Mapping[str, Any] | None, where: str = "config") -> T:
    """Build dataclass ``cls`` from ``data``; missing keys keep their defaults (a key
    without a default is required: its absence is a ConfigError naming it)."""
    data = dict(data or {})
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    hints = typing.get_type_hints(cls)
    unknown = [k for k in data if k not in fields]
    if unknown:
        key = unknown[0]
        raise ConfigError(
            f"{where}: unknown key {key!r}{did_you_mean(str(key), list(fields))}; "
            f"valid keys: {', '.join(fields)}"
        )
    required = [name for name, f in fields.items() if name not in data
                and f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING]
    if required:
        raise ConfigError(f"{where}: missing key{'s' if len(required) > 1 else ''} "
                          f"{', '.join(required)}")
    kwargs = {k: _coerce(v, hints[k], key_path(where, k)) for k, v in data.items()}
    try:
        return cls(**kwargs)
    except ConfigError as exc:  # a range check: name the file, unless a nested one did
        text = str(exc)
        if text.startswith(where):
            raise
        outer, _, last = where.rpartition(": ")
        if outer and text.startswith(f"{last}."):  # "physics.x must be": once, not twice
            raise ConfigError(f"{outer}: {text}") from None
        raise ConfigError(f"{where}: {text}") from None
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from None


class _ConfigLoader(yaml.SafeLoader):
    """yaml.SafeLoader, with two of YAML 1.1's surprises taken out of config files: a
    key given twice is an error (PyYAML keeps the last one silently), and ``1e-3``
    is the number it looks like (YAML 1.1 wants ``1.0e-3``, and reads ``1e-3`` as a
    string, which a config then refuses as "not a number")."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # ``<<: *anchor``: its keys may be overridden, as YAML says
            key = self.construct_object(key_node, deep=deep)
            if not isinstance(key, Hashable):
                continue  # SafeConstructor refuses it ("found unhashable key")
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice (first at line "
                    f"{seen[key].start_mark.line + 1})", key_node.start_mark)
            seen[key] = key_node
        return super().construct_mapping(node, deep=deep)


_ConfigLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9](?:_?[0-9])*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"))


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping, turning I/O and syntax problems into ConfigError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        hint = ""
        if path.suffix != ".yaml" and path.with_name(path.name + ".yaml").is_file():
            hint = f"; did you mean {path.with_name(path.name + '.yaml')}?"
        raise ConfigError(f"{path}: cannot read ({exc.strerror}){hint}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: expected UTF-8 text, found byte "
                          f"0x{exc.object[exc.start]:02x} at byte {exc.start}") from None
    try:
        data = yaml.load(text, Loader=_ConfigLoader)  # a SafeLoader: no Python objects
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        loc = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        raise ConfigError(f"{loc}: invalid YAML ({getattr(exc, 'problem', exc)})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    return data


def require(condition: bool, message: str) -> None:
    """Raise ConfigError(message) unless condition: for __post_init__ range checks."""
    if not condition:
        raise ConfigError(message)


def config_dir() -> Path:
    """The config/ folder: the source tree's in a checkout, else share/psp_ros/config."""
    here = Path(__file__).resolve().parent.parent / "config"
    if here.is_dir():
        return here
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("psp_ros")) / "config"
    except (ImportError, KeyError) as exc:  # not installed as a ROS package either
        raise ConfigError("cannot find psp_ros's config/ folder; is psp_ros installed?") from exc
