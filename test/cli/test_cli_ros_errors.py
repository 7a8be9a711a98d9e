"""Mistakes in front of the ROS commands: one line, exit 2, at once (no graph is joined)."""

import pytest

from psp_ros.cli.main import main


def test_swap_to_an_unknown_team_is_refused_without_looking_for_a_launcher(capsys):
    assert main(["swap-opponent", "opp_zz", "--timeout", "30"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("psp-ros swap-opponent: error: unknown team 'opp_zz' (did you "
                           "mean 'opp_b'?); valid: idle, non-planning, opp_a, opp_b, psp, "
                           "random-plans, external")


@pytest.mark.parametrize("command", [["topic", "list"], ["node", "list"],
                                     ["team", "status"], ["swap-opponent", "opp_b"],
                                     ["bench", "distributed"]])
def test_a_bad_ros_domain_id_is_refused_before_joining_the_graph(monkeypatch, capsys,
                                                                 command):
    monkeypatch.setenv("ROS_DOMAIN_ID", "abc")
    assert main(command) == 2
    err = capsys.readouterr().err
    assert "ROS_DOMAIN_ID='abc' is not a domain: use an integer in 0..232" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_a_headless_command_does_not_read_ros_domain_id(monkeypatch, capsys):
    monkeypatch.setenv("ROS_DOMAIN_ID", "abc")
    from psp_ros.config import config_dir

    assert main(["plans", "check", str(config_dir() / "plans" / "pool30")]) == 0


@pytest.mark.parametrize("command", [["topic", "echo"], ["topic", "hz"], ["topic", "info"],
                                     ["bag", "record"]])
def test_a_name_that_is_no_topic_name_is_refused_at_once(capsys, tmp_path, command):
    # A wait for it would never end: no node can publish it.
    extra = ["-o", str(tmp_path / "bag")] if command[0] == "bag" else []
    assert main([*command, "bad topic!", *extra]) == 2
    assert capsys.readouterr().err == (
        f"psp-ros {' '.join(command)}: error: 'bad topic!' is not a topic name: topic name "
        f"must not contain characters other than alphanumerics, '_', or '/'\n")
    assert not (tmp_path / "bag").exists()
