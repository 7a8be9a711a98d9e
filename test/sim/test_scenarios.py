"""Rule scenarios declared as data in config/scenarios/*.yaml."""

from pathlib import Path

import pytest

from psp_ros.config import ConfigError
from psp_ros.sim.scenario import check_expectations, load_scenario, run_scenario

SCENARIOS = sorted((Path(__file__).parents[2] / "config" / "scenarios").glob("*.yaml"))


def test_there_are_scenarios_for_every_rule():
    names = {p.stem for p in SCENARIOS}
    assert {"goal", "kick_in", "corner_kick", "goal_kick", "kick_off_after_goal", "post"} <= names


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_scenario(path):
    scenario = load_scenario(path)
    assert scenario.expect, f"{path.name} has no expectations"
    run = run_scenario(scenario)
    assert check_expectations(scenario, run) == []


def test_expectations_can_fail(tmp_path):
    # The checker must notice a wrong expectation, or every scenario test would pass.
    text = (SCENARIOS[0].parent / "goal.yaml").read_text().replace("score: [1, 0]",
                                                                    "score: [0, 1]")
    bad = tmp_path / "goal.yaml"
    bad.write_text(text)
    scenario = load_scenario(bad)
    problems = check_expectations(scenario, run_scenario(scenario))
    assert problems == ["score [1, 0] != [0, 1]"]


def test_bad_scenario_file_names_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("play_mode: half_time\ncycles: 3\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: play_mode: unknown play mode 'half_time'"):
        load_scenario(bad)
