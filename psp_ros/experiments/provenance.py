"""Which code a match was played with: a digest of its source that ignores the prose.

The experiment runner reuses a stored run only if its fingerprint matches, and config
files alone do not say how a team plays: a change to an opponent's shape in
``psp_ros/teams`` changes every result against it. So the fingerprint also carries a
digest of the code that decides a match (the simulator, skills, teams, plans,
learner and the match loop). The digest is taken over each file's syntax tree with
docstrings removed (comments never reach the tree), so editing documentation keeps the
stored runs and editing code replays them. Config files count the same way, by their
parsed content (``config_digest``): a reworded comment in learning.yaml replays nothing.
"""

from __future__ import annotations

import ast
import hashlib
import json
from collections.abc import Iterable
from functools import cache
from pathlib import Path

import psp_ros
from psp_ros.config import load_yaml

# What a headless match runs, relative to the package root: sub-packages, then modules.
MATCH_PACKAGES = ("sim", "skills", "teams", "plans", "learning")
MATCH_MODULES = ("config.py", "experiments/match.py", "experiments/metrics.py")

_DOCUMENTED = (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)


def _strip_docstrings(tree: ast.AST) -> None:
    for node in ast.walk(tree):
        if not isinstance(node, _DOCUMENTED) or not node.body:
            continue
        first = node.body[0]
        if (isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)):
            node.body = node.body[1:] or [ast.Pass()]


def source_digest(root: Path, files: Iterable[Path]) -> str:
    """sha256 (16 hex digits) of the files' paths under ``root`` and docstring-free ASTs."""
    h = hashlib.sha256()
    for path in sorted(files):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        _strip_docstrings(tree)
        h.update(path.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(ast.dump(tree).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def config_digest(path: Path) -> str:
    """sha256 (16 hex digits) of a YAML file's parsed content, blind to comments and layout."""
    content = json.dumps(load_yaml(path), sort_keys=True)
    return hashlib.sha256(content.encode()).hexdigest()[:16]


def match_files(root: Path) -> list[Path]:
    """The source files of ``MATCH_PACKAGES`` and ``MATCH_MODULES`` under ``root``."""
    files = [p for pkg in MATCH_PACKAGES for p in (root / pkg).rglob("*.py")]
    return files + [root / module for module in MATCH_MODULES]


@cache
def match_code_digest() -> str:
    """The digest of the installed psp_ros code that decides a match (cached per process)."""
    root = Path(psp_ros.__file__).resolve().parent
    return source_digest(root, match_files(root))
