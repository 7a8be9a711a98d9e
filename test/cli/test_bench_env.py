"""``psp-ros bench env``: its lines and JSON, the SuperSuit case, bad options."""

from __future__ import annotations

import importlib.util
import json

import pytest

from psp_ros.cli import bench_env
from psp_ros.cli.main import main
from psp_ros.envs.soccer import ACTION_TYPES


def test_the_forms_are_the_envs() -> None:
    assert bench_env.ACTION_TYPES == ACTION_TYPES


def run_bench(capsys: pytest.CaptureFixture[str], *options: str) -> tuple[list[str], dict]:
    assert main(["bench", "env", "--cycles", "100", "--repeat", "2", *options]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    return lines, json.loads(lines[-1])


def test_every_figure_beside_the_match(capsys: pytest.CaptureFixture[str]) -> None:
    lines, result = run_bench(capsys)
    assert result["bench"] == "env" and result["repeat"] == 2
    keys = ["parallel_dict", "parallel_discrete", "parallel_box", "aec"]
    if importlib.util.find_spec("supersuit") is not None:
        keys.append("supersuit")
        assert result["supersuit_skipped"] is None
    else:
        assert "not installed" in result["supersuit_skipped"]
    assert result["match_cycles_per_s"] > 0
    for key in keys:
        assert result[f"{key}_steps_per_s"] > 0 and result[f"{key}_over_match"] > 0, key
    assert [line.split(":")[0] for line in lines[:2]] == ["round 1/2", "round 2/2"]
    assert lines[2].startswith("headless match (non-planning vs opp_a)")
    assert "Parallel API, box actions" in lines[5] and "of the match" in lines[5]
    assert lines[6].startswith("AEC API (parallel_to_aec), discrete actions")


def test_dict_actions_skip_the_vector_env(capsys: pytest.CaptureFixture[str]) -> None:
    lines, result = run_bench(capsys, "--action-type", "dict")
    assert "supersuit_steps_per_s" not in result
    assert "cannot batch dict actions" in result["supersuit_skipped"]
    assert lines[-2].startswith("SuperSuit vector env: skipped, ")


@pytest.mark.parametrize(("option", "words"), [
    (["--cycles", "50"], "--cycles must be >= 100"),
    (["--repeat", "0"], "--repeat must be >= 1"),
    (["--copies", "0"], "--copies must be >= 1"),
])
def test_bad_options_are_one_line(capsys: pytest.CaptureFixture[str], option: list[str],
                                  words: str) -> None:
    assert main(["bench", "env", *option]) == 2
    assert words in capsys.readouterr().err
