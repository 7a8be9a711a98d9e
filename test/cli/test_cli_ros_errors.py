"""Mistakes in front of the ROS commands: one line, exit 2, at once (no graph is joined)."""

import pytest

from psp_ros.cli.main import main


def test_swap_to_an_unknown_team_is_refused_without_looking_for_a_launcher(capsys):
    assert main(["swap-opponent", "opp_zz", "--timeout", "30"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("psp-ros swap-opponent: error: unknown team 'opp_zz' (did you "
                           "mean 'opp_b'?); valid: idle, non-planning, opp_a, opp_b, psp, "
                           "random-plans")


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
