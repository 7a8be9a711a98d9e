"""``psp-ros param`` against a live match: what the nodes run with, read back."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from nodes_harness import python_module, wait_for


def param(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    # A generous --timeout (unless the call gives one): discovery of the node and its
    # services takes seconds in a loaded CI run.
    timeout = () if "--timeout" in args else ("--timeout", "30")
    return subprocess.run(python_module("psp_ros.cli.main", "param", *args, *timeout),
                          env=env, capture_output=True, text=True, timeout=120)


def given(run_dir: Path, name: str) -> dict:
    """The parameters the launcher wrote for a node (its params file's ``/**`` block)."""
    return yaml.safe_load((run_dir / f"{name}.yaml").read_text())["/**"]["ros__parameters"]


@pytest.mark.ros
def test_param_reads_what_the_nodes_run_with(launch: Callable, ros_env: dict[str, str],
                                             tmp_path: Path) -> None:
    from rclpy.parameter import parameter_dict_from_yaml_file, parameter_value_to_python

    _, run_dir = launch(max_cycles=0, players_per_process=11, lockstep_timeout=2.5)
    referee_log = run_dir / "referee.log"
    wait_for(lambda: referee_log.exists() and "kick-off" in referee_log.read_text(), 90,
             what="kick-off")

    # dump: every parameter the launcher gave the referee, with its value, as a params
    # file that rclpy's own loader reads.
    dump = param(ros_env, "dump", "/psp/referee")
    assert dump.returncode == 0, dump.stderr
    dumped = yaml.safe_load(dump.stdout)["/psp/referee"]["ros__parameters"]
    assert given(run_dir, "referee").items() <= dumped.items()
    assert dumped["lockstep_timeout"] == 2.5 and dumped["use_sim_time"] is False
    path = tmp_path / "referee_dump.yaml"
    path.write_text(dump.stdout)
    loaded = parameter_dict_from_yaml_file(str(path), target_nodes=["/psp/referee"])
    values = {k: parameter_value_to_python(v.value) for k, v in loaded.items()}
    assert {k: v if isinstance(v, (bool, int, float, str)) else list(v)
            for k, v in values.items()} == dumped

    # list and get, as ros2 param prints them; a name without / is the match's node.
    listed = param(ros_env, "list", "referee")
    assert listed.returncode == 0, listed.stderr
    assert listed.stdout.splitlines() == [f"  {n}" for n in sorted(dumped)]
    got = param(ros_env, "get", "referee", "lockstep_timeout")
    assert (got.returncode, got.stdout) == (0, "Double value is: 2.5\n"), got.stderr
    got = param(ros_env, "get", "/psp/player_4", "unum")
    assert got.stdout == "Integer value is: 4\n", got.stderr
    got = param(ros_env, "get", "player_4", "team", "--hide-type")
    assert got.stdout == given(run_dir, "players")["team"] + "\n", got.stderr

    # describe: the descriptor each parameter is declared with.
    described = param(ros_env, "describe", "player_4", "unum")
    assert described.returncode == 0, described.stderr
    for line in ("Parameter name: unum", "  Type: integer", "    Read only: true",
                 "    Min value: 1", "    Max value: 11"):
        assert line in described.stdout.splitlines(), described.stdout

    # set: the nodes read their parameters once, so rclpy refuses (read-only), and the
    # value is what it was.
    refused = param(ros_env, "set", "referee", "lockstep_timeout", "5.0")
    assert refused.returncode == 1 and "read-only" in refused.stderr, refused
    got = param(ros_env, "get", "referee", "lockstep_timeout", "--hide-type")
    assert got.stdout == "2.5\n"

    # Names that are not there: one line saying what is, exit 1.
    typo = param(ros_env, "get", "refere", "mode", "--timeout", "8")
    assert typo.returncode == 1 and "Did you mean /psp/referee?" in typo.stderr, typo
    assert "Traceback" not in typo.stderr
    typo = param(ros_env, "get", "referee", "lockstep")
    assert typo.returncode == 1, typo
    assert "has no parameter 'lockstep'. Did you mean lockstep_timeout?" in typo.stderr

    # node info: the endpoints of a node, in ros2 node info's sections. In one process
    # the players share one world-state subscription, on the first player's node.
    info = subprocess.run(python_module("psp_ros.cli.main", "node", "info", "referee",
                                        "--timeout", "30"),
                          env=ros_env, capture_output=True, text=True, timeout=120)
    assert info.returncode == 0, info.stderr
    lines = info.stdout.splitlines()
    assert lines[0] == "/psp/referee"
    heads = [lines.index(f"  {h}:") for h in ("Subscribers", "Publishers", "Service Servers",
                                              "Service Clients")]
    assert heads == sorted(heads)
    subscribed, published = lines[heads[0]:heads[1]], lines[heads[1]:heads[2]]
    assert "    /psp/right/command: psp_ros_msgs/msg/TeamCommand" in subscribed
    assert "    /psp/world_state: psp_ros_msgs/msg/WorldState" in published
    assert "    /psp/referee/get_parameters: rcl_interfaces/srv/GetParameters" in lines
    for unum, subscribes in ((1, True), (2, False)):
        info = subprocess.run(python_module("psp_ros.cli.main", "node", "info",
                                            f"player_{unum}", "--timeout", "30"),
                              env=ros_env, capture_output=True, text=True, timeout=120)
        assert info.returncode == 0, info.stderr
        assert ("    /psp/world_state: psp_ros_msgs/msg/WorldState" in info.stdout) \
            is subscribes, info.stdout
        assert f"    /psp/left/player_{unum}/command: psp_ros_msgs/msg/PlayerCommand" \
            in info.stdout
