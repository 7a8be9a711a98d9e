"""Source locations and the one error type of the plan language.

Every problem found while reading plan files (unreadable file, malformed text, unknown
name, wrong arity, inconsistent numbering, ...) is a :class:`PlanError`; a pool or a
file with several bad plans raises :class:`PlanPoolError`, a ``PlanError`` that holds
them all. Callers therefore need a single ``except PlanError`` and print
``exc.errors`` one per line.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class SourceLoc:
    """A position in a plan file: 1-based line and column (0, 0 = the whole file)."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        if self.line <= 0:
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


NOWHERE = SourceLoc("<none>", 0, 0)


class PlanError(ValueError):
    """A plan file is wrong; ``str()`` is ``file:line:column: message``."""

    def __init__(self, message: str, loc: SourceLoc = NOWHERE) -> None:
        super().__init__(f"{loc}: {message}")
        self.message = message
        self.loc = loc

    @property
    def file(self) -> str:
        return self.loc.file

    @property
    def line(self) -> int:
        return self.loc.line

    @property
    def column(self) -> int:
        return self.loc.column

    @property
    def errors(self) -> tuple[PlanError, ...]:
        """The individual errors (just this one): same interface as PlanPoolError."""
        return (self,)


class PlanPoolError(PlanError):
    """Several plan errors at once (one per bad plan or file); location of the first."""

    def __init__(self, errors: Sequence[PlanError]) -> None:
        if not errors:
            raise ValueError("PlanPoolError needs at least one error")
        flat = tuple(e for err in errors for e in err.errors)
        super().__init__(flat[0].message, flat[0].loc)
        self.args = ("\n".join(str(e) for e in flat),)
        self._errors = flat

    @property
    def errors(self) -> tuple[PlanError, ...]:
        return self._errors


def raise_collected(errors: Sequence[PlanError]) -> None:
    """Raise nothing, the single error, or a PlanPoolError holding all of them."""
    if len(errors) == 1:
        raise errors[0]
    if errors:
        raise PlanPoolError(errors)


def unknown_name(what: str, name: str, valid: Iterable[str], hint: str = "") -> str:
    """Message for an unknown ``name``: the closest valid one, then the full list."""
    options = sorted(set(valid))
    lowered = {o.lower(): o for o in options}
    close = difflib.get_close_matches(name.lower(), list(lowered), n=1)
    suggestion = f"; did you mean {lowered[close[0]]!r}?" if close else ""
    return f"unknown {what} {name!r}{suggestion}{hint}; valid: {', '.join(options)}"
