"""Rule scenarios declared as data in config/scenarios/*.yaml."""

import dataclasses
from pathlib import Path

import pytest

from psp_ros.config import ConfigError
from psp_ros.sim.scenario import (
    EXPECT_KEYS,
    check_expectations,
    load_scenario,
    run_scenario,
)

SCENARIOS = sorted((Path(__file__).parents[2] / "config" / "scenarios").glob("*.yaml"))


def test_there_are_scenarios_for_every_rule():
    names = {p.stem for p in SCENARIOS}
    assert {"goal", "kick_in", "corner_kick", "goal_kick", "kick_off_after_goal", "post"} <= names
    # ... for both teams: a rule applied to the wrong side would pass the left-only ones
    assert {"goal_right", "kick_in_left", "corner_kick_right", "goal_kick_left"} <= names
    # ... and for the reward options the learner may be given
    assert {"possession_reward", "possession_own_half"} <= names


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


def test_a_misspelt_expectation_is_refused(tmp_path):
    # check_expectations skips keys it does not know: a typo would make a test that
    # cannot fail, so the loader refuses it and lists the valid keys.
    text = (SCENARIOS[0].parent / "goal.yaml").read_text().replace("score:", "scroe:")
    bad = tmp_path / "goal.yaml"
    bad.write_text(text)
    with pytest.raises(ConfigError, match=r"goal.yaml: expect: unknown keys \['scroe'\]; "
                                          r"valid: \['ball_pos', .*'score'"):
        load_scenario(bad)


def test_every_scenario_expectation_key_is_checked():
    # EXPECT_KEYS and check_expectations must agree: each key, set to a wrong value,
    # gives a problem (ball_tolerance only widens ball_pos, so it is left out; own_halves
    # needs a run with a player outside his half, below).
    sc = load_scenario(SCENARIOS[0].parent / "kick_off_after_goal.yaml")
    run = run_scenario(sc)
    wrong = {"modes": ["goal_right"], "final_mode": "play_on", "score": [0, 1],
             "reward_total": 5.0, "ball_pos": [10.0, 10.0], "ball_vel_x_sign": 1.0,
             "min_distance": {"side": "right", "distance": 60.0}}
    assert set(wrong) | {"ball_tolerance", "own_halves"} == EXPECT_KEYS
    for key, value in wrong.items():
        sc_bad = dataclasses.replace(sc, expect={key: value})
        assert check_expectations(sc_bad, run), key
    away = load_scenario(SCENARIOS[0].parent / "possession_reward.yaml")  # left 9 at x 30
    away = dataclasses.replace(away, expect={"own_halves": True})
    assert check_expectations(away, run_scenario(away)) == [
        "a player is outside his own half at the kick-off"]
