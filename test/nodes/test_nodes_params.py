"""Node parameters: ranges and choices refused at start-up (exit 2, one line), YAML files
through --params-file, and the referee's bounded lockstep wait with misses counted."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from nodes_harness import python_module

from psp_ros.config import config_dir

NODES = config_dir() / "nodes"


def run(env: dict[str, str], module: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(python_module(module, *args), env=env, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.ros
@pytest.mark.parametrize(("module", "args", "words"), [
    ("psp_ros.ros.player_node", ["-p", "unum:=12"], "unum: 12 is out of range [1, 11]"),
    ("psp_ros.ros.player_node", ["-p", "team:=nope"], "team: 'nope' is not one of"),
    ("psp_ros.ros.player_node", ["-p", "seed:=-1"], "seed: -1 is out of range"),
    ("psp_ros.ros.player_node", ["-p", "unum:=2.5"], "unum: expected an integer"),
    ("psp_ros.ros.player_node", ["-p", "sim_config:=/no/such.yaml"], "cannot read"),
    ("psp_ros.ros.player_node", ["-p", "team:=psp", "-p", "reset_trace:=true"],
     "reset_trace: needs policy_in"),
    ("psp_ros.ros.opponent_node", ["-p", "team:=opp_z"], "team: 'opp_z' is not one of"),
    ("psp_ros.ros.referee_node", ["-p", "mode:=fast"], "mode: 'fast' is not one of"),
    ("psp_ros.ros.referee_node", ["-p", "lockstep_timeout:=0.0"], "lockstep_timeout"),
    ("psp_ros.ros.referee_node", ["-p", "left_unums:=[1,1]"], "must be distinct"),
    ("psp_ros.ros.referee_node", ["-p", "left_unums:=[]"],
     "left_unums: needs at least one uniform number (1..11)"),
    ("psp_ros.ros.referee_node", ["-p", "summary_path:=/no/such/dir/s.json"],
     "summary_path: no such folder '/no/such/dir' (create it first)"),
    ("psp_ros.ros.referee_node", ["-p", "summary_path:=/tmp"],
     "summary_path: '/tmp' is a folder, not a file"),
    ("psp_ros.ros.referee_node", ["--params-file", "/no/such/params.yaml"],
     "params file /no/such/params.yaml: no such file (check the path; "
     "config/nodes/referee.yaml is an example)"),
    ("psp_ros.ros.player_node", ["--params-file", "/no/such/params.yaml"],
     "params file /no/such/params.yaml: no such file (check the path; "
     "config/nodes/player.yaml is an example)"),
    ("psp_ros.ros.players_node", ["--params-file", "/no/such/params.yaml"],
     "params file /no/such/params.yaml: no such file"),
    ("psp_ros.ros.players_node", ["-r", "__node:=foo"],
     "-r __node:=foo would give all 11 player nodes the same name"),
    # a whole number for a decimal is accepted (the error is the misspelt name's)
    ("psp_ros.ros.referee_node", ["-p", "lockstep_timeout:=5", "-p", "lockstep_timout:=5"],
     "unknown parameter lockstep_timout for node referee; its parameters: seed,"),
])
def test_bad_parameters_are_refused(ros_env: dict[str, str], module: str, args: list[str],
                                    words: str) -> None:
    result = run(ros_env, module, "--ros-args", *args)
    assert result.returncode == 2, result.stderr
    assert words in result.stderr
    assert "Traceback" not in result.stderr and "/project/src" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if ": error: " in line]
    assert len(errors) == 1, result.stderr


@pytest.mark.ros
def test_bad_value_in_a_params_file(ros_env: dict[str, str], tmp_path: Path) -> None:
    params = tmp_path / "player.yaml"
    params.write_text((NODES / "player.yaml").read_text().replace("unum: 1 ", "unum: 99 "))
    result = run(ros_env, "psp_ros.ros.player_node", "--ros-args", "--params-file",
                 str(params))
    assert result.returncode == 2 and "unum: 99 is out of range" in result.stderr


@pytest.mark.ros
def test_a_params_file_for_another_node_is_refused(ros_env: dict[str, str],
                                                  tmp_path: Path) -> None:
    # rcl would apply none of it, and the node would play on its defaults (as player 1
    # of the non-planning team, beside a match's own player 1).
    params = tmp_path / "for_the_referee.yaml"
    params.write_text("/psp/referee:\n  ros__parameters:\n    unum: 5\n")
    result = run(ros_env, "psp_ros.ros.player_node", "--ros-args", "--params-file",
                 str(params))
    assert result.returncode == 2, result.stderr
    assert f"psp-ros-player: error: params file {params} has no section for /psp/player_1 " \
           f"(its sections: /psp/referee)" in result.stderr


@pytest.mark.ros
@pytest.mark.parametrize(("sections", "argv", "words"), [
    # a dump of another match's player: the node to start instead
    (["/m2/player_3"], [], "params file {0} has no section for /psp/player_1 (its sections: "
     "/m2/player_3), so none of it applies: start the node it is for, /m2/player_3 "
     "(--unum 3 --ros-args -r __ns:=/m2), or name the node ('/psp/player_1:')"),
    (["/psp/player_3"], ["--unum", "1"], "start the node it is for, /psp/player_3 "
     "(--unum 3), or"),
    (["/psp/player_3", "/psp/player_5"], [], "the params files have sections for 2 players "
     "in /psp (/psp/player_3, /psp/player_5): say which this node is with --unum N"),
])
def test_a_params_file_for_other_players_is_refused(ros_env: dict[str, str], tmp_path: Path,
                                                    sections: list[str], argv: list[str],
                                                    words: str) -> None:
    params = tmp_path / "players.yaml"
    params.write_text("".join(f"{s}:\n  ros__parameters:\n    seed: 5\n" for s in sections))
    result = run(ros_env, "psp_ros.ros.player_node", *argv, "--ros-args", "--params-file",
                 str(params))
    assert result.returncode == 2, result.stderr
    assert words.format(params) in result.stderr
    errors = [line for line in result.stderr.splitlines() if ": error: " in line]
    assert len(errors) == 1, result.stderr


@pytest.mark.ros
def test_referee_alone_counts_every_miss(ros_env: dict[str, str], tmp_path: Path) -> None:
    """No player answers: each cycle waits lockstep_timeout, then no-ops, all counted."""
    summary_path = tmp_path / "summary.json"
    result = run(ros_env, "psp_ros.ros.referee_node", "--ros-args",
                 "--params-file", str(NODES / "referee.yaml"),
                 "-p", "max_cycles:=15", "-p", "startup_timeout:=0.3",
                 "-p", "lockstep_timeout:=0.02", "-p", "linger:=0.0",
                 "-p", f"summary_path:={summary_path}")
    assert result.returncode == 0, result.stderr
    printed = json.loads(result.stdout.strip().splitlines()[-1])
    summary = json.loads(summary_path.read_text())
    assert printed == summary
    assert summary["time_over"] is True and summary["cycles"] == 15
    assert summary["misses"]["cycles"] == 15
    assert summary["misses"]["left"] == {str(u): 15 for u in range(1, 12)}
    assert summary["misses"]["right"] == 15
    assert summary["misses"]["total"] == 12 * 15
    assert "kick-off without player_1" in result.stderr


@pytest.mark.ros
@pytest.mark.parametrize("value", ["abc", "233"])
def test_a_bad_ros_domain_id_is_one_line(ros_env: dict[str, str], value: str) -> None:
    env = {**ros_env, "ROS_DOMAIN_ID": value}
    result = subprocess.run(python_module("psp_ros.ros.referee_node"), env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip() == (f"psp-ros-referee: error: ROS_DOMAIN_ID={value!r} is "
                                     "not a domain: use an integer in 0..232 (e.g. export "
                                     "ROS_DOMAIN_ID=42), or unset it for 0")


@pytest.mark.ros
@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_the_referee_keeps_time_with_use_sim_time_on(ros_env: dict[str, str], tmp_path: Path,
                                                     mode: str) -> None:
    """use_sim_time is routine on every node of a launch file; the referee, which is the
    clock, must not wait for a /clock only it publishes (its timers are wall timers)."""
    summary_path = tmp_path / "summary.json"
    result = run(ros_env, "psp_ros.ros.referee_node", "--ros-args",
                 "--params-file", str(NODES / "referee.yaml"), "-p", "use_sim_time:=true",
                 "-p", f"mode:={mode}", "-p", "cycle_period:=0.01",
                 "-p", "max_cycles:=15", "-p", "startup_timeout:=0.3",
                 "-p", "lockstep_timeout:=0.02", "-p", "linger:=0.0",
                 "-p", f"summary_path:={summary_path}")
    assert result.returncode == 0, result.stderr
    summary = json.loads(summary_path.read_text())
    assert summary["time_over"] is True and summary["cycles"] == 15


PARAM_PEER = str(Path(__file__).with_name("param_peer.py"))


@pytest.mark.ros
@pytest.mark.parametrize(("node", "argv", "name", "value", "kept"), [
    # the referee waits for its players (60 s): it is up while the peer asks
    ("/psp/referee", ["psp_ros.ros.referee_node", "--ros-args", "-p", "startup_timeout:=60.0"],
     "max_cycles", "5", 0),
    ("/psp/player_1", ["psp_ros.ros.player_node"], "team", "opp_b", "non-planning"),
])
def test_a_parameter_set_at_run_time_is_refused_not_ignored(
        ros_env: dict[str, str], spawn, node: str, argv: list[str], name: str, value: str,
        kept: object) -> None:
    """The nodes read their parameters at start-up; a ``ros2 param set`` later would be
    acknowledged and change nothing, so it is refused (read-only descriptors)."""
    spawn("node", python_module(*argv))
    result = subprocess.run([sys.executable, PARAM_PEER, node, name, value], env=ros_env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert answer["successful"] is False and "read-only" in answer["reason"]
    assert answer["value"] == kept


@pytest.mark.parametrize(("module", "params"), [
    ("psp_ros.ros.referee_node", "referee_node"), ("psp_ros.ros.opponent_node", "opponent_node"),
    ("psp_ros.ros.player_node", "player_node"), ("psp_ros.ros.players_node", "player_node")])
def test_help_lists_the_parameters_and_starts_nothing(module: str, params: str) -> None:
    import importlib

    result = subprocess.run(python_module(module, "--help"), capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert "ROS parameters (--ros-args -p NAME:=VALUE" in result.stdout
    for spec in importlib.import_module(f"psp_ros.ros.{params}").PARAMS:
        assert f"\n  {spec.name} (" in result.stdout
    assert "match_summary" not in result.stdout  # the referee used to run a match


def test_a_node_refuses_an_argument_it_does_not_have() -> None:
    result = subprocess.run(python_module("psp_ros.ros.referee_node", "fast"),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "unrecognized arguments: fast" in result.stderr
