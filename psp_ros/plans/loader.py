"""Plan files and plan pools.

A pool is every ``*.plan`` file of a directory (sorted by file name; not recursive)
or an explicit list of files, in that order. Errors of all files are collected and
raised together as one :class:`PlanPoolError` (a :class:`PlanError`).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from psp_ros.plans.errors import PlanError, PlanPoolError, SourceLoc, raise_collected
from psp_ros.plans.nodes import Plan
from psp_ros.plans.parser import duplicate_name_errors, parse_plans
from psp_ros.plans.printer import format_plan

PLAN_SUFFIX = ".plan"


def load_plan_file(path: str | Path) -> list[Plan]:
    """Parse one plan file (UTF-8). Raises PlanError, or PlanPoolError for several plans."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise PlanError(f"cannot read plan file ({exc.strerror})", SourceLoc(str(path), 0, 0)
                        ) from None
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark, as some editors write, is fine
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        column = len(before[before.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
        raise PlanError(f"expected UTF-8 text, found byte 0x{data[exc.start]:02x}",
                        SourceLoc(str(path), line, column)) from None
    plans = parse_plans(text, str(path))
    if not plans:  # nothing but comments: a pool would silently miss what was meant
        raise PlanError("no plan in this file: expected (define (NAME) ...)",
                        SourceLoc(str(path), 1, 1))
    return plans


def plan_files(paths: str | Path | Sequence[str | Path]) -> list[Path]:
    """The files a pool spec names: a directory's ``*.plan`` files sorted by name, files
    as given. A missing path or a directory without plan files is a PlanError."""
    if isinstance(paths, str | Path):
        paths = [paths]
    files: list[Path] = []
    errors: list[PlanError] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.suffix == PLAN_SUFFIX and f.is_file())
            if not found:
                errors.append(PlanError(f"no *{PLAN_SUFFIX} files in directory",
                                        SourceLoc(str(p), 0, 0)))
            files.extend(found)
        elif p.exists():
            files.append(p)
        else:
            errors.append(PlanError("no such file or directory", SourceLoc(str(p), 0, 0)))
    raise_collected(errors)
    return files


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
    """Load a pool from a directory or plan files; collects every error of every file.

    ``name`` defaults to the directory's (or single file's) name without suffix.
    Duplicate plan names across files are errors.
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
        if isinstance(paths, str | Path):
            single = Path(paths)
            name = single.resolve().name if single.is_dir() else single.stem
        else:
            name = "+".join(f.stem for f in files)
    return PlanPool(name, tuple(plans), tuple(str(f) for f in files))
