"""``psp-ros plans check|show`` through ``register`` on a fresh argparse parser."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from psp_ros.cli.plans import check_command, register, show_command

EXAMPLES = Path(__file__).resolve().parents[2] / "config" / "plans" / "examples"
GOOD = """(define (good) (:plan_precondition (ball_owner ours))
  ((:agentnumber 2) (role a (closest_to ball)) (role b (unum 9)))
  ((:stagenumber 1) (:stage_1_success (ball_owner b)) (:action1 (pass a b))))
"""


def run(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="psp-ros")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    return args.func(args)


def test_register_sets_the_verb_functions() -> None:
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers(dest="command"))
    assert parser.parse_args(["plans", "check", "x"]).func is check_command
    assert parser.parse_args(["plans", "show", "x"]).func is show_command
    with pytest.raises(SystemExit):
        parser.parse_args(["plans"])  # a verb is required


def test_check_ok(capsys: pytest.CaptureFixture[str]) -> None:
    n_files = len(list(EXAMPLES.glob("*.plan")))
    assert run("plans", "check", str(EXAMPLES)) == 0
    out = capsys.readouterr().out
    assert out.startswith("ok: ") and out.endswith(f" plans in {n_files} files\n")


def test_check_prints_each_error_on_its_own_line(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.plan"
    good.write_text(GOOD)
    bad = tmp_path / "bad.plan"
    bad.write_text(GOOD.replace("good", "bad").replace("(unum 9)", "(unum 99)")
                   + GOOD.replace("good", "worse").replace("ours", "mine"))
    assert run("plans", "check", str(tmp_path), str(tmp_path / "missing")) == 1
    captured = capsys.readouterr()
    assert captured.out.splitlines() == [
        f"{tmp_path / 'missing'}: no such file or directory",
        f"{bad}:2:62: expected a uniform number in 1..11, found 99",
        f"{bad}:4:49: unknown ball owner 'mine'; valid: a, b, none, ours, theirs",
    ]
    assert "3 errors in 2 files" in captured.err


def test_check_single_good_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.plan"
    good.write_text(GOOD)
    assert check_command(argparse.Namespace(paths=[str(good), str(good)])) == 0
    assert capsys.readouterr().out == "ok: 1 plan in 1 file\n"


def test_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = tmp_path / "good.plan"
    good.write_text(GOOD)
    assert run("plans", "show", str(good)) == 0
    assert capsys.readouterr().out.splitlines() == [
        f"plan good  ({good}:1:1)",
        "  precondition: (ball_owner ours)",
        "  roles (2):",
        "    a  <- (closest_to ball)",
        "    b  <- (unum 9)",
        "  stages (1):",
        "    stage 1",
        "      precondition: true",
        "      success:      (ball_owner b)",
        "      failure:      false",
        "      else:         false",
        "      action 1:     (pass a b)",
    ]


def test_show_examples_and_a_bad_file(tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert run("plans", "show", str(EXAMPLES / "one_two.plan")) == 0
    assert "plan one_two" in capsys.readouterr().out
    bad = tmp_path / "bad.plan"
    bad.write_text("(define (x)")
    assert run("plans", "show", str(bad)) == 1
    assert capsys.readouterr().out == (
        f"{bad}:1:12: expected ')' to close the '(' at 1:1, found end of file\n")


def test_standalone_main(capsys: pytest.CaptureFixture[str]) -> None:
    from psp_ros.cli.plans import main

    assert main(["plans", "check", str(EXAMPLES)]) == 0
    assert capsys.readouterr().out.startswith("ok: ")


def test_pool_paths_are_found_as_the_other_commands_find_them(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # --pool plans/pool30 works from any folder (under config/): so do check and show
    monkeypatch.chdir(tmp_path)
    assert run("plans", "check", "plans/pool30") == 0
    assert capsys.readouterr().out == "ok: 30 plans in 7 files\n"
    assert run("plans", "show", "config/plans/pool30/centre.plan") == 0
    assert capsys.readouterr().out.startswith("plan centre_through_ball  (")
