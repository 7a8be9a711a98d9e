"""``psp-ros`` itself: a subcommand's mistakes show its own usage, every command's
--help says what it does, a file error reads without its errno."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from psp_ros.cli.main import build_parser, main


@pytest.mark.parametrize(("argv", "prog"), [
    (["node", "list", "-x"], "psp-ros node list"),
    (["node", "-x", "list"], "psp-ros node"),
    (["topic", "echo", "/t", "--bogus"], "psp-ros topic echo"),
    (["match", "--foo"], "psp-ros match"),
    (["team", "status", "extra"], "psp-ros team status"),
])
def test_unknown_arguments_are_refused_by_the_subcommand_in_one_line(capsys, argv, prog):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err  # no usage block before the mistake
    assert err.startswith(f"{prog}: error: unrecognized arguments: ")
    assert err.endswith(f" ({prog} --help lists the options)\n")


def _subcommands(parser, prefix=()):
    """(words, parser) of every command and verb, depth first."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield (*prefix, name), sub
                yield from _subcommands(sub, (*prefix, name))


def test_every_command_describes_itself_in_its_help():
    found = dict(_subcommands(build_parser()))
    assert ("report",) in found and ("bench", "headless") in found
    for words, parser in found.items():
        assert parser.description, " ".join(words)
    assert found[("report",)].description == ("One Markdown page with every figure and "
                                              "the table.")
    assert "One Markdown page" in found[("report",)].format_help()


def test_report_into_a_missing_folder_is_one_line_without_errno(capsys, tmp_path: Path):
    run = tmp_path / "results" / "figx"
    run.mkdir(parents=True)
    (run / "summary.json").write_text(json.dumps({
        "experiment": "figx", "title": "Fig. X", "methods": {}, "seeds": [1], "hours": 1,
        "opponent": "opp_a"}))
    out = tmp_path / "nonexist" / "r.md"
    with pytest.raises(SystemExit) as exit_:  # refused as the option is parsed
        main(["report", str(tmp_path / "results"), "--out", str(out)])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err == (
        f"psp-ros report: error: argument --out: {out}: no folder '{tmp_path / 'nonexist'}' "
        "(create it first)\n")
    assert "Errno" not in err


@pytest.mark.parametrize(("argv", "words"), [
    (["match"], "match"), (["topic", "echo", "/t"], "topic echo"),
    (["plans", "check", "x"], "plans check"), (["bench", "headless"], "bench headless"),
    (["team", "status"], "team status"), (["node", "list"], "node list"),
])
def test_error_lines_name_the_command_and_its_verb(argv, words):
    from psp_ros.cli.main import command_words

    assert command_words(build_parser().parse_args(argv)) == words


def test_ctrl_c_while_the_commands_import_is_one_line(monkeypatch, capsys):
    """A Ctrl-C before a command runs (its modules take a second to import) is
    ``psp-ros: interrupted`` and 130, as one during the command is."""
    import psp_ros.cli.main as cli

    def interrupted() -> argparse.ArgumentParser:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["match"]) == 130
    assert capsys.readouterr().err == "psp-ros: interrupted\n"


@pytest.mark.parametrize("argv", [
    ["experiment", "config/experiments/fig4.yaml", "--out", ""],
    ["match", "--learning", ""], ["match", "--render", ""], ["launch", ""],
    ["report", ""], ["report", "--out", ""], ["bench", "distributed", "--run-dir", ""],
])
def test_an_empty_path_is_refused_not_taken_for_the_working_directory(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "expected a path, got an empty one" in capsys.readouterr().err
