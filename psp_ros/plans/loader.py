"""Plan files and plan pools.

A pool is a ``.plan`` file, or a folder: first the pools its manifest ``pool.yaml``
includes (``include: [../pool30]``, paths relative to the manifest), in the order listed,
then the folder's own ``*.plan`` files sorted by file name (not recursive). A list of
files and folders is their pools one after another; a file reached twice counts once,
at its first place. Errors of all files are collected and raised together as one
:class:`PlanPoolError` (a :class:`PlanError`).
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from psp_ros.plans.errors import (
    PlanError,
    PlanPoolError,
    SourceLoc,
    raise_collected,
    unknown_name,
)
from psp_ros.plans.nodes import Plan
from psp_ros.plans.parser import duplicate_name_errors, parse_plans
from psp_ros.plans.printer import format_plan

PLAN_SUFFIX = ".plan"
# A pool folder's manifest and its keys.
MANIFEST = "pool.yaml"
MANIFEST_KEYS = ("include",)
_POOL_PATH = "a pool folder or .plan file, relative to this file"
_STR = "tag:yaml.org,2002:str"


def load_plan_file(path: str | Path) -> list[Plan]:
    """Parse one plan file (UTF-8). Raises PlanError, or PlanPoolError for several plans."""
    path = Path(path)
    plans = parse_plans(_read_text(path, "plan file"), str(path))
    if not plans:  # nothing but comments: a pool would silently miss what was meant
        raise PlanError("no plan in this file: expected (define (NAME) ...)",
                        SourceLoc(str(path), 1, 1))
    return plans


def _read_text(path: Path, what: str) -> str:
    """A file's UTF-8 text; PlanError at the first byte that is not UTF-8."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise PlanError(f"cannot read {what} ({exc.strerror})", SourceLoc(str(path), 0, 0)
                        ) from None
    try:
        return data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is fine
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        column = len(before[before.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
        raise PlanError(f"expected UTF-8 text, found byte 0x{data[exc.start]:02x}",
                        SourceLoc(str(path), line, column)) from None


def plan_files(paths: str | Path | Sequence[str | Path]) -> list[Path]:
    """The files of the pools ``paths`` names, in pool order: a folder's included pools'
    files, then its ``*.plan`` files sorted by name; a file as given. A missing path, a
    folder without plans or a bad manifest is a PlanError (all of them collected)."""
    if isinstance(paths, str | Path):
        paths = [paths]
    found = _Found()
    for p in map(Path, paths):
        found.pool(p)
    raise_collected(found.errors)
    return found.files


def pool_includes(path: str | Path) -> list[Path]:
    """The pools a pool folder's manifest includes, in its order ([] for a plan file or
    a folder without a manifest). PlanError for a bad manifest."""
    folder = _folder_of(Path(path))
    if not folder.is_dir() or not (folder / MANIFEST).is_file():
        return []
    return [p for p, _ in read_manifest(folder / MANIFEST)]


def _folder_of(path: Path) -> Path:
    """A pool named by its manifest (``pool45/pool.yaml``) is its folder's pool."""
    return path.parent if path.name == MANIFEST and path.is_file() else path


def _shown(path: Path) -> Path:
    """``path`` for messages and ``PlanPool.files``: ``a/pool45/../pool30`` as a/pool30."""
    return Path(os.path.normpath(path))


class _Found:
    """The files found so far (each once), the errors, and the folders being expanded."""

    def __init__(self) -> None:
        self.files: list[Path] = []
        self.errors: list[PlanError] = []
        self._seen: set[Path] = set()
        self._open: list[tuple[Path, Path]] = []  # (resolved, shown) folders, outermost first

    def add(self, file: Path) -> None:
        key = file.resolve()
        if key not in self._seen:
            self._seen.add(key)
            self.files.append(file)

    def pool(self, path: Path, named_at: SourceLoc | None = None) -> None:
        """Add the files of the pool at ``path``; ``named_at``: the include naming it."""
        path = _folder_of(path)
        if path.is_dir():
            self._folder(path, named_at)
        elif path.exists():
            self.add(path)
        elif named_at is None:
            self.errors.append(PlanError("no such file or directory", SourceLoc(str(path), 0, 0)))
        else:
            self.errors.append(PlanError(f"included pool {str(path)!r} does not exist: "
                                         f"expected {_POOL_PATH}", named_at))

    def _folder(self, path: Path, named_at: SourceLoc | None) -> None:
        key = path.resolve()
        opened = [resolved for resolved, _ in self._open]
        if key in opened:
            chain = [str(shown) for _, shown in self._open[opened.index(key):]] + [str(path)]
            self.errors.append(PlanError(f"include cycle {' -> '.join(chain)}: a pool "
                                         f"cannot include itself, even through others",
                                         named_at or SourceLoc(str(path), 0, 0)))
            return
        manifest = path / MANIFEST
        includes: list[tuple[Path, SourceLoc]] = []
        if manifest.is_file():
            try:
                includes = read_manifest(manifest)
            except PlanError as exc:
                self.errors.extend(exc.errors)
                return
        self._open.append((key, path))
        for included, loc in includes:
            self.pool(included, loc)
        self._open.pop()
        own = sorted(f for f in path.iterdir() if f.suffix == PLAN_SUFFIX and f.is_file())
        if not own and not includes:
            what = (f"no *{PLAN_SUFFIX} files in directory" if named_at is None else
                    f"included pool {str(path)!r} has no *{PLAN_SUFFIX} files")
            self.errors.append(PlanError(what, named_at or SourceLoc(str(path), 0, 0)))
        for f in own:
            self.add(f)


def read_manifest(path: str | Path) -> list[tuple[Path, SourceLoc]]:
    """The pools a ``pool.yaml`` includes, each with where it is named, its path joined
    to the manifest's folder. PlanError (at the line) for anything but ``include:``
    with a list of paths (or one path): bad YAML, unknown keys, other values."""
    path = Path(path)
    text = _read_text(path, "pool manifest")
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        loc = _loc(path, mark) if mark is not None else SourceLoc(str(path), 0, 0)
        problem = getattr(exc, "problem", None) or str(exc)
        context = getattr(exc, "context", None) or ""
        if context.startswith("expected"):  # "expected a single document", "but found ..."
            problem = f"{context}, {problem}"
        raise PlanError(f"invalid YAML ({problem})", loc) from None
    if root is None or _is_null(root):  # an empty manifest includes nothing
        return []
    if not isinstance(root, yaml.MappingNode):
        raise PlanError(f"expected a mapping such as 'include: [../pool30]', found "
                        f"{_kind(root)}", _loc(path, root.start_mark))
    errors: list[PlanError] = []
    includes: list[tuple[Path, SourceLoc]] = []
    seen: dict[str, SourceLoc] = {}
    for key, value in root.value:
        where = _loc(path, key.start_mark)
        if not isinstance(key, yaml.ScalarNode):
            errors.append(PlanError(f"expected a key ({', '.join(MANIFEST_KEYS)}), found "
                                    f"{_kind(key)}", where))
            continue
        name = key.value
        if name not in MANIFEST_KEYS:
            errors.append(PlanError(unknown_name("pool manifest key", name, MANIFEST_KEYS),
                                    where))
            continue
        if name in seen:
            errors.append(PlanError(f"key {name!r} given twice (first at {seen[name]})",
                                    where))
            continue
        seen[name] = where
        if _is_null(value):  # "include:" left empty: nothing included
            items = []
        else:
            items = value.value if isinstance(value, yaml.SequenceNode) else [value]
        for item in items:
            if isinstance(item, yaml.ScalarNode) and item.tag == _STR and item.value:
                includes.append((_shown(path.parent / item.value), _loc(path, item.start_mark)))
            else:
                errors.append(PlanError(f"expected {_POOL_PATH}, found {_kind(item)}",
                                        _loc(path, item.start_mark)))
    raise_collected(errors)
    return includes


def _loc(path: Path, mark: yaml.Mark) -> SourceLoc:
    return SourceLoc(str(path), mark.line + 1, mark.column + 1)


def _is_null(node: yaml.Node) -> bool:
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def _kind(node: yaml.Node) -> str:
    """How a YAML node reads in a message: a list, a mapping, or the scalar itself."""
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if node.tag == _STR:
        return f"{node.value!r}" if node.value else "an empty string"
    return node.value or "null"


@dataclass(frozen=True, slots=True)
class PlanPool:
    """The plans a team can choose from, in a fixed order (files, then order in file).

    ``identity`` hashes the canonical text of the plans in order: it changes when a
    plan's meaning, name or position changes, not with comments or layout, so a
    checkpoint can tell which pool its statistics were collected with. It is derived
    from ``plans`` (also by ``dataclasses.replace``), never given.
    """

    name: str
    plans: tuple[Plan, ...]
    files: tuple[str, ...]
    identity: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "identity", pool_identity(self.plans))

    def __len__(self) -> int:
        return len(self.plans)

    def __iter__(self) -> Iterator[Plan]:
        return iter(self.plans)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.plans)

    def index(self, name: str) -> int:
        return self.names.index(name)


def pool_identity(plans: Sequence[Plan]) -> str:
    digest = hashlib.sha256("".join(format_plan(p) for p in plans).encode("utf-8"))
    return "sha256:" + digest.hexdigest()[:16]


def load_pool(paths: str | Path | Sequence[str | Path], name: str | None = None) -> PlanPool:
    """Load a pool from a folder (with the pools its ``pool.yaml`` includes) or plan
    files; collects every error of every file.

    ``name`` defaults to the folder's (or single file's) name without suffix, or the
    files' names joined by ``+``. Duplicate plan names across files, included ones
    too, are errors.
    """
    files = plan_files(paths)
    plans: list[Plan] = []
    errors: list[PlanError] = []
    for f in files:
        try:
            plans.extend(load_plan_file(f))
        except PlanError as exc:
            errors.extend(exc.errors)
    errors.extend(duplicate_name_errors(plans))
    if errors:
        raise PlanPoolError(errors)
    if name is None:
        named = [paths] if isinstance(paths, str | Path) else paths
        name = "+".join(map(_pool_name, named))
    return PlanPool(name, tuple(plans), tuple(str(f) for f in files))


def _pool_name(path: str | Path) -> str:
    """A pool's default name: its folder's name, or its file's without the suffix."""
    path = _folder_of(Path(path))
    return path.resolve().name if path.is_dir() else path.stem
