"""``psp-ros param dump NODE > f.yaml`` reads back through ``--params-file f.yaml`` into
the node it came from, for every node kind, as real processes."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from nodes_harness import Proc, python_module, stop_group, wait_for

# Each kind of node, started with parameters that are not its defaults, and the same
# program started again with only the dumps: the lone players without --unum (their
# dump's section, /psp/player_3, names them), the one in /m2 moved there again.
# (what it is, the program first, its ROS arguments, the program again, its ROS
# arguments but the params files, the nodes with the words their log says once up)
SEED = "seed:=7"
KINDS = [
    # the referee waits for its players this long before kick-off: up while dumped
    ("referee", ["psp_ros.ros.referee_node"],
     ["-p", SEED, "-p", "startup_timeout:=600.0", "-p", "lockstep_timeout:=3.5"],
     ["psp_ros.ros.referee_node"], [], {"/psp/referee": "lockstep match, seed 7"}),
    ("player", ["psp_ros.ros.player_node", "--unum", "3"], ["-p", SEED, "-p", "team:=opp_b"],
     ["psp_ros.ros.player_node"], [], {"/psp/player_3": "player 3 ready (opp_b)"}),
    ("players", ["psp_ros.ros.players_node", "--unums", "2,5"],
     ["-p", SEED, "-p", "team:=random-plans"], ["psp_ros.ros.players_node", "--unums", "2,5"],
     [], {"/psp/player_2": "player 2 ready", "/psp/player_5": "player 5 ready"}),
    ("opponent", ["psp_ros.ros.opponent_node"], ["-p", SEED, "-p", "team:=opp_b"],
     ["psp_ros.ros.opponent_node"], [], {"/psp/opponent": "opponent opp_b ready"}),
    ("player_m2", ["psp_ros.ros.player_node", "--unum", "4"],
     ["-r", "__ns:=/m2", "-p", SEED, "-p", "team:=opp_a"],
     ["psp_ros.ros.player_node"], ["-r", "__ns:=/m2"],
     {"/m2/player_4": "player 4 ready (opp_a)"}),
]
READY = {kind: words for kind, *_, words in KINDS}


def dump(env: dict[str, str], node: str) -> str:
    namespace, _, name = node.rpartition("/")
    result = subprocess.run(
        python_module("psp_ros.cli.main", "param", "dump", name, "--namespace", namespace,
                      "--timeout", "60"),
        env=env, capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, f"param dump {node}: {result.stderr}"
    return result.stdout


def dump_all(env: dict[str, str], nodes: list[str]) -> dict[str, str]:
    with ThreadPoolExecutor(len(nodes)) as pool:
        return dict(zip(nodes, pool.map(lambda n: dump(env, n), nodes), strict=True))


def wait_ready(procs: dict[str, Proc]) -> None:
    for kind, proc in procs.items():
        words = READY[kind]
        wait_for(lambda p=proc, w=words: all(s in p.output() for s in w.values())
                 or p.proc.poll() is not None, 120, what=f"{kind} up")
        assert proc.proc.poll() is None, f"{kind} ended:\n{proc.output()}"


@pytest.mark.ros
def test_a_dump_reads_back_into_the_node_it_came_from(spawn: Callable[..., Proc],
                                                      ros_env: dict[str, str],
                                                      tmp_path: Path) -> None:
    first = {kind: spawn(f"{kind}_first", python_module(*program, "--ros-args", *ros_args))
             for kind, program, ros_args, *_ in KINDS}
    wait_ready(first)
    nodes = [node for words in READY.values() for node in words]
    dumped = dump_all(ros_env, nodes)
    for proc in first.values():
        stop_group(proc.pid, proc.proc)
    files = {}
    for node, text in dumped.items():
        assert list(yaml.safe_load(text)) == [node], text
        files[node] = tmp_path / f"{node.strip('/').replace('/', '_')}.yaml"
        files[node].write_text(text)

    again = {}
    for kind, _, _, program, ros_args, words in KINDS:
        params = [a for node in words for a in ("--params-file", str(files[node]))]
        again[kind] = spawn(f"{kind}_again",
                            python_module(*program, "--ros-args", *ros_args, *params))
    wait_ready(again)
    assert dump_all(ros_env, nodes) == dumped
