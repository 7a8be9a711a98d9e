"""Typed configuration: unknown keys, wrong types and out-of-range values are refused."""

import pytest

from psp_ros.config import ConfigError, load_yaml
from psp_ros.sim.config import SimConfig, load_sim_config


def test_default_config_file_matches_the_dataclass_defaults():
    assert load_sim_config() == SimConfig()


def test_unknown_key_suggests_the_closest():
    with pytest.raises(ConfigError, match=r"unknown key 'ball_decy' \(did you mean 'ball_decay'"):
        load_sim_config({"physics": {"ball_decy": 0.9}})


def test_wrong_type_names_the_key():
    with pytest.raises(ConfigError, match=r"sim.physics.ball_decay: expected a number"):
        load_sim_config({"physics": {"ball_decay": "fast"}})


@pytest.mark.parametrize("value", [float("nan"), float("inf")])
def test_non_finite_numbers_are_refused(value):
    with pytest.raises(ConfigError, match="finite"):
        load_sim_config({"physics": {"ball_size": value}})


def test_range_check():
    with pytest.raises(ConfigError, match="player_decay must be in"):
        load_sim_config({"physics": {"player_decay": 0.0}})


def test_kickoff_formation_must_be_eleven_in_own_half():
    with pytest.raises(ConfigError, match="11 positions"):
        load_sim_config({"kickoff_formation": [[-10.0, 0.0]]})
    formation = [[-10.0, 0.0]] * 10 + [[5.0, 0.0]]
    with pytest.raises(ConfigError, match=r"kickoff_formation\[10\]"):
        load_sim_config({"kickoff_formation": formation})


def test_yaml_syntax_error_has_file_line_column(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("physics:\n  ball_decay: [0.9\n")
    with pytest.raises(ConfigError, match=r"bad.yaml:\d+:\d+: invalid YAML"):
        load_yaml(bad)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_yaml(tmp_path / "nope.yaml")


def test_a_range_error_in_a_file_names_the_file_and_the_key_once(tmp_path):
    # A flat key and a nested one: the section is not written twice
    # ("sim.yaml: physics: physics.ball_decay ...").
    path = tmp_path / "sim.yaml"
    path.write_text("physics: {ball_decay: 1.5}\n")
    with pytest.raises(ConfigError) as info:
        load_sim_config(path)
    assert str(info.value) == f"{path}: physics.ball_decay must be in (0, 1)"
    path.write_text("kickoff_formation: [[0, 0]]\n")
    with pytest.raises(ConfigError) as info:
        load_sim_config(path)
    assert str(info.value) == f"{path}: kickoff_formation must list 11 positions"
    path.write_text("reward: {goal_for: .nan}\n")
    with pytest.raises(ConfigError, match=rf"^{path}: reward"):
        load_sim_config(path)


def test_a_key_given_twice_is_an_error_with_both_lines(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text("pitch:\n  length: 105.0\nseed: 1\npitch: {}\n")
    with pytest.raises(ConfigError) as exc:
        load_yaml(path)
    assert str(exc.value) == (f"{path}:4:1: invalid YAML (key 'pitch' given twice (first at "
                              f"line 1))")


def test_an_exponent_without_a_dot_is_a_number(tmp_path):
    """YAML 1.1 (PyYAML) reads 1e-3 as a string; in a config it is the number."""
    path = tmp_path / "n.yaml"
    path.write_text("a: 1e-300\nb: -2E5\nc: 1.5e3\nd: 1e\ne: 12\nf: 0.5\n")
    assert load_yaml(path) == {"a": 1e-300, "b": -2e5, "c": 1500.0, "d": "1e", "e": 12,
                               "f": 0.5}
    import yaml

    assert yaml.safe_load("a: 1e-3") == {"a": "1e-3"}  # PyYAML's own loader is untouched


def test_a_file_that_is_not_utf8_names_itself(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"seed: 1\n\xcb\xff\n")
    with pytest.raises(ConfigError, match=r"bin\.yaml: expected UTF-8 text, found byte 0xcb "
                                          r"at byte 8$"):
        load_yaml(path)


def test_missing_required_keys_are_named_in_the_projects_words():
    """Not dataclass's "__init__() missing 2 required positional arguments"."""
    import dataclasses

    from psp_ros.config import from_mapping

    @dataclasses.dataclass
    class Spec:
        title: str
        opponent: str
        hours: float = 1.0

    with pytest.raises(ConfigError) as exc:
        from_mapping(Spec, {"hours": 2.0}, "spec.yaml")
    assert str(exc.value) == "spec.yaml: missing keys title, opponent"
    with pytest.raises(ConfigError, match=r"^spec\.yaml: missing key opponent$"):
        from_mapping(Spec, {"title": "t"}, "spec.yaml")
    assert from_mapping(Spec, {"title": "t", "opponent": "o"}, "spec.yaml").hours == 1.0


def test_merge_keys_still_merge_and_an_unhashable_key_is_one_error(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text("base: &b {x: 1, y: 2}\nk:\n  <<: *b\n  y: 3\nf: .5e3\ng: 1_e3\nv: 1.2.3\n")
    assert load_yaml(path) == {"base": {"x": 1, "y": 2}, "k": {"x": 1, "y": 3}, "f": 500.0,
                               "g": "1_e3", "v": "1.2.3"}
    path.write_text("? [1, 2]\n: 3\n")
    with pytest.raises(ConfigError, match=r"m\.yaml:1:3: invalid YAML \(found unhashable key\)"):
        load_yaml(path)
