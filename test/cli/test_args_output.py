"""``output_file``/``output_problem`` (psp_ros.args): an output a command could not
write is refused before the work, as ``match --render`` does."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from psp_ros.args import output_file, output_problem


def test_a_writable_output_is_taken(tmp_path: Path) -> None:
    assert output_file(".md")(str(tmp_path / "r.md")) == tmp_path / "r.md"
    assert output_problem(Path("r.MD"), (".md",)) is None  # the working directory


@pytest.mark.parametrize(("name", "problem"), [
    ("nonexist/r.md", "no folder '{tmp}/nonexist' (create it first)"),
    ("r.txt", "expected a .md file"),
    ("folder.md", "is a folder (give a file name in it)"),  # found after the work, else
])
def test_an_output_that_cannot_be_written_is_refused(tmp_path: Path, name: str,
                                                     problem: str) -> None:
    path = str(tmp_path / name)
    (tmp_path / "folder.md").mkdir()
    with pytest.raises(argparse.ArgumentTypeError) as err:
        output_file(".md")(path)
    assert str(err.value) == f"{path}: {problem.format(tmp=tmp_path)}"


def test_a_refused_output_option_shows_the_usage(capsys, tmp_path: Path) -> None:
    parser = argparse.ArgumentParser(prog="psp-ros report")
    parser.add_argument("--out", type=output_file(".md"))
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--out", str(tmp_path / "no" / "r.md")])
    assert exc.value.code == 2
    assert capsys.readouterr().err.splitlines()[-1] == (
        f"psp-ros report: error: argument --out: {tmp_path}/no/r.md: no folder "
        f"'{tmp_path}/no' (create it first)")
