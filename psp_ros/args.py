"""argparse types that reject bad values with a message (never a traceback), and where
the paths users give are looked for."""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit 2: argparse would print the
    whole usage first. Where the mistake is an option the parser does not know, or one
    it misses, the line says where the options are listed."""

    def error(self, message: str) -> NoReturn:
        hint = (f" ({self.prog} --help lists the options)"
                if message.startswith(("unrecognized arguments",
                                       "the following arguments are required")) else "")
        self.exit(2, f"{self.prog}: error: {message}{hint}\n")


def _checked(text: str, parse: Callable[[str], float], kind: str, ok: Callable[[float], bool],
             expected: str) -> float:
    """``parse(text)`` if it gives a value that is ``ok``; else an ArgumentTypeError."""
    try:
        value = parse(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"{expected}, got {text!r}")
    return value


def positive_float(text: str) -> float:
    return _checked(text, float, "a number", lambda v: math.isfinite(v) and v > 0.0,
                    "expected a number > 0")


def nonneg_float(text: str) -> float:
    return _checked(text, float, "a number", lambda v: math.isfinite(v) and v >= 0.0,
                    "expected a number >= 0")


def seed(text: str) -> int:
    return int(_checked(text, int, "an integer seed", lambda v: v >= 0, "seeds are >= 0"))


def positive_int(text: str) -> int:
    return int(_checked(text, int, "a whole number", lambda v: v >= 1,
                        "expected a number >= 1"))


def weights(text: str) -> tuple[float, ...]:
    """``"16,16,0"``: finite numbers separated by commas (a theta)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected numbers separated by commas like 16,16,0, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
    return values


def given_path(text: str) -> Path:
    """An argparse type: a path, refusing the empty one (``Path("")`` is the working
    directory, which a user who typed ``--pool ""`` did not mean)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, got an empty one")
    return Path(text)


def user_path(path: str | Path) -> Path:
    """A path a user gave: from the working directory if it is there, else under
    config/ (the config files name their pools that way, e.g. ``plans/pool30``), else
    from the folder that holds config/ (README's ``config/plans/pool30``, from any
    working directory), else as given, for the caller's "no such file" error
    (``not_found_text`` names the places)."""
    given = Path(path)
    if given.exists() or given.is_absolute():
        return given
    for place, _ in user_path_places(given)[1:]:  # plans/pool30, config/plans/pool30
        if place.exists():
            return place
    return given


def user_path_places(path: str | Path) -> list[tuple[Path, str]]:
    """Where ``user_path`` looks for ``path``, in order, each with what the place is (the
    working directory once, when it is the folder of config/)."""
    from psp_ros.config import config_dir

    given = Path(path)
    if given.is_absolute():
        return [(given, "as given")]
    places = [(Path.cwd() / given, "the working directory"), (config_dir() / given, "config/"),
              (config_dir().parent / given, "the folder of config/")]
    return [p for i, p in enumerate(places) if p[0] not in [q for q, _ in places[:i]]]


def not_found_text(what: str, path: str | Path) -> str:
    """``no such plan pool 'plans/nosuch'; looked in ...``: every place ``user_path``
    tried."""
    places = ", ".join(f"{place} ({where})" for place, where in user_path_places(path))
    return f"no such {what} {str(path)!r}; looked in {places}"


def output_problem(path: Path, suffixes: tuple[str, ...] = ()) -> str | None:
    """Why a command could not write ``path`` (its suffix, its folder), or None: checked
    before the work, not after (a long run would lose its output to a typo)."""
    if suffixes and path.suffix.lower() not in suffixes:
        return f"expected a {' / '.join(suffixes)} file"
    if path.is_dir():
        return "is a folder (give a file name in it)"
    folder = path.parent
    if not folder.is_dir():
        return f"no folder {str(folder)!r} (create it first)"
    if not os.access(folder, os.W_OK):
        return f"folder {str(folder)!r} is not writable"
    return None


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """An argparse type for a file the command writes: ``type=output_file(".md")``
    refuses ``/nonexist/r.md`` at once (``output_problem``), with the command's usage."""
    def parse(text: str) -> Path:
        path = given_path(text)
        problem = output_problem(path, tuple(s.lower() for s in suffixes))
        if problem:
            raise argparse.ArgumentTypeError(f"{text}: {problem}")
        return path

    return parse
