"""Bad ROS arguments and params files of the node processes: one line, the file named,
no C source locations, what to do next; exit 2 (psp_ros.ros.runtime)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rclpy.utilities import remove_ros_args

from psp_ros.ros.node_params import NodeConfigError
from psp_ros.ros.player_node import unum_from_sections
from psp_ros.ros.runtime import (
    misplaced_ros_args,
    node_name_remap,
    params_file_problems,
    params_files,
    ros_args_error_text,
)


def expected(node: str = "/psp/player_3", example: str = "player") -> str:
    """What the error says a params file must look like, for one node."""
    return (f"expected the node name ('/**:' for every node, or e.g. '{node}:'), under it "
            f"'ros__parameters:', under that the parameters, as in config/nodes/{example}.yaml "
            f"and the launcher's RUN_DIR/NAME.yaml")


def rcl_error(*ros_args: str) -> Exception:
    """The exception rcl gives for ``--ros-args ROS_ARGS``."""
    with pytest.raises(Exception) as err:  # rclpy's own error classes
        remove_ros_args(["prog", "--ros-args", *ros_args])
    return err.value


def test_a_params_file_without_ros_parameters(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("player:\n  unum: 3\n")
    text = ros_args_error_text(rcl_error("--params-file", str(bad)), "psp-ros-player")
    assert text == (f"params file {bad}: cannot have a value before ros__parameters at "
                    f"line 2; {expected()}")


def test_a_params_file_that_is_not_yaml(tmp_path: Path) -> None:
    bad = tmp_path / "broken.yaml"
    bad.write_text("a: [\n")
    text = ros_args_error_text(rcl_error("--params-file", str(bad)), "psp-ros-players")
    assert text.startswith(f"params file {bad}: ") and text.endswith(expected())
    assert "/project/src" not in text and ".c:" not in text


def test_a_params_file_that_does_not_exist(tmp_path: Path) -> None:
    missing = tmp_path / "missing.yaml"
    text = ros_args_error_text(rcl_error("--params-file", str(missing)), "psp-ros-referee")
    assert text == (f"params file {missing}: no such file (check the path; "
                    f"config/nodes/referee.yaml is an example)")


@pytest.mark.parametrize(("ros_args", "text"), [
    (["-p", "unum"], "-p unum: expected NAME:=VALUE with a YAML value, e.g. -p unum:=7 or "
                     "-p left_unums:=[1,2]"),
    (["-r", "bad"], "-r bad: expected FROM:=TO, e.g. -r __ns:=/other"),
    (["--log-level", "loud"], "--log-level loud: expected debug, info, warn, error or fatal "
                              "(or NAME:=LEVEL)"),
    (["--params-file"], "--params-file needs a value after it: --ros-args --params-file FILE"),
    (["-p"], "-p needs a value after it: --ros-args -p unum:=7"),
    (["--unum", "3"], "unknown ROS arguments after --ros-args: --unum 3 (ROS arguments are "
                      "-p NAME:=VALUE, --params-file FILE, -r FROM:=TO and --log-level LEVEL; "
                      "end them with -- before the program's own options)"),
])
def test_other_bad_ros_arguments(ros_args: list[str], text: str) -> None:
    assert ros_args_error_text(rcl_error(*ros_args), "psp-ros-player") == text


@pytest.mark.parametrize(("plain", "text"), [
    (["--params-file", "x.yaml"], "unrecognized arguments: --params-file x.yaml (ROS "
                                  "arguments go after --ros-args: --ros-args --params-file "
                                  "x.yaml)"),
    (["--unum", "3", "-p", "seed:=2", "-r", "a:=b"],
     "unrecognized arguments: -p seed:=2 -r a:=b (ROS arguments go after --ros-args: "
     "--ros-args -p seed:=2 -r a:=b)"),
    (["--unum", "3"], None),
    ([], None),
])
def test_ros_arguments_before_ros_args(plain: list[str], text: str | None) -> None:
    assert misplaced_ros_args(plain) == text


def node(env: dict[str, str], module: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", module, *args], env=env,
                          capture_output=True, text=True, timeout=60)


@pytest.mark.ros
@pytest.mark.parametrize("module", ["psp_ros.ros.player_node", "psp_ros.ros.players_node",
                                    "psp_ros.ros.referee_node", "psp_ros.ros.opponent_node"])
def test_a_node_refuses_a_params_file_before_ros_args(ros_env: dict[str, str],
                                                      module: str) -> None:
    # The referee and the opponent used to start without it, on their defaults.
    result = node(ros_env, module, "--params-file", "x.yaml")
    assert result.returncode == 2, result.stdout + result.stderr
    prog = "psp-ros-" + module.rsplit(".", 1)[1].removesuffix("_node")
    assert result.stderr.strip() == (
        f"{prog}: error: unrecognized arguments: --params-file x.yaml (ROS arguments go "
        f"after --ros-args: --ros-args --params-file x.yaml)")


@pytest.mark.ros
def test_a_node_names_a_bad_params_file_in_one_line(ros_env: dict[str, str],
                                                    tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("player:\n  unum: 3\n")
    for module, prog, name in (("psp_ros.ros.player_node", "player", "/psp/player_3"),
                               ("psp_ros.ros.referee_node", "referee", "/psp/referee")):
        result = node(ros_env, module, "--ros-args", "--params-file", str(bad))
        assert result.returncode == 2, result.stderr
        # One line: neither rcl's own "[ERROR] [rcl]: ..." log nor its C locations.
        assert result.stderr.strip().splitlines() == [
            f"psp-ros-{prog}: error: params file {bad}: cannot have a value before "
            f"ros__parameters at line 2; {expected(name, prog)}"]


def test_a_cpp_source_location_is_left_out_too() -> None:
    exc = RuntimeError("failed to initialize logging: spdlog logging backend doesn't "
                       "currently support external configuration, at "
                       "/project/src/rcl_logging_spdlog.cpp:116")
    assert ros_args_error_text(exc) == ("failed to initialize logging: spdlog logging "
                                        "backend doesn't currently support external "
                                        "configuration")


@pytest.mark.parametrize(("argv", "rule"), [
    (["p", "--ros-args", "-r", "__node:=foo"], "__node:=foo"),
    (["p", "--ros-args", "-p", "seed:=2", "--remap", "__name:=bar", "--"], "__name:=bar"),
    (["p", "--ros-args", "-r", "player_3:__node:=foo"], None),  # renames one node only
    (["p", "--ros-args", "-r", "/psp/world_state:=/ws"], None),
    (["p", "-r", "__node:=foo"], None),  # not a ROS argument (misplaced_ros_args says so)
    (["p", "--ros-args", "-r", "__ns:=/x", "--", "-r", "__node:=foo"], None),
])
def test_the_remap_that_renames_every_node_of_a_process(argv: list[str], rule) -> None:
    assert node_name_remap(argv) == rule


# Params-file sections and whether rcl applies them to node /psp/player_5: a
# bare name is /player_5 to rcl (root namespace), nested mappings are namespaces.
SECTIONS = [
    ("player_9:\n", False), ("/psp/player_9:\n", False), ("player_5:\n", False),
    ("/**:\n", True), ("/*/player_5:\n", True), ("/psp/player_5:\n", True),
    ("psp/player_5:\n", True), ("/psp/*:\n", True), ("psp:\n  player_5:\n", True),
    ("player_9:\n  ros__parameters: {seed: 1}\n/psp/player_5:\n", True),
]

# What the refusal says of the files that do not apply: a section for the same kind of
# node (a player) elsewhere is the node to start instead.
HINTS = {
    "player_9:\n": "start the node it is for, /player_9 (--ros-args -r __ns:=/), or ",
    "/psp/player_9:\n": "start the node it is for, /psp/player_9, or ",
    "player_5:\n": "start the node it is for, /player_5 (--ros-args -r __ns:=/), or ",
}


def _params_file(path: Path, head: str) -> Path:
    indent = " " * (len(head.splitlines()[-1]) - len(head.splitlines()[-1].lstrip()) + 2)
    path.write_text(f"{head}{indent}ros__parameters:\n{indent}  seed: 3\n")
    return path


@pytest.mark.parametrize(("head", "applies"), SECTIONS)
def test_a_params_file_for_other_nodes_is_refused(tmp_path: Path, head: str,
                                                      applies: bool) -> None:
    path = _params_file(tmp_path / "p.yaml", head)
    argv = ["player", "--unum", "5", "--ros-args", "--params-file", str(path)]
    warnings = params_file_problems(argv, ["/psp/player_5"])
    if applies:
        assert warnings == []
    else:
        assert len(warnings) == 1 and warnings[0].startswith(
            f"params file {path} has no section for /psp/player_5 (its sections: ")
        assert warnings[0].endswith(f"so none of it applies: {HINTS[head]}name the node "
                                    "('/psp/player_5:') or use '/**:' for every node")
    # after the ROS arguments end, --params-file is the program's, not rcl's
    assert params_file_problems(["player", "--ros-args", "--", "--params-file", str(path)],
                                ["/psp/player_5"]) == []


@pytest.mark.parametrize(("prog", "head", "nodes", "hint"), [
    # the player programs name the option that makes the node that player
    ("psp-ros-player", "/psp/player_3:\n", ["/psp/player_1"],
     "start the node it is for, /psp/player_3 (--unum 3), or "),
    ("psp-ros-players", "/m2/player_3:\n", ["/psp/player_1", "/psp/player_2"],
     "start the node it is for, /m2/player_3 (--unums 3 --ros-args -r __ns:=/m2), or "),
    ("psp-ros-referee", "m2:\n  referee:\n", ["/psp/referee"],
     "start the node it is for, /m2/referee (--ros-args -r __ns:=/m2), or "),
    # another kind of node, or a pattern: no node to start instead
    ("psp-ros-referee", "/psp/opponent:\n", ["/psp/referee"], ""),
    ("psp-ros-player", "/m2/*:\n", ["/psp/player_1"], ""),
])
def test_a_refused_file_names_the_node_it_is_for(tmp_path: Path, prog: str, head: str,
                                                 nodes: list[str], hint: str) -> None:
    path = _params_file(tmp_path / "p.yaml", head)
    problems = params_file_problems(["x", "--ros-args", "--params-file", str(path)], nodes,
                                    prog)
    assert len(problems) == 1
    assert problems[0].endswith(f"so none of it applies: {hint}name the node "
                                f"('{nodes[0]}:') or use '/**:' for every node"), problems


@pytest.mark.ros
@pytest.mark.parametrize(("head", "applies"), SECTIONS)
def test_the_warning_agrees_with_what_rcl_applies(ros_env: dict[str, str], tmp_path: Path,
                                                  head: str, applies: bool) -> None:
    import rclpy

    path = _params_file(tmp_path / "p.yaml", head)
    context = rclpy.Context()
    rclpy.init(args=["x", "--ros-args", "--params-file", str(path)], context=context)
    try:
        node = rclpy.create_node("player_5", namespace="psp", context=context,
                                 start_parameter_services=False, enable_rosout=False)
        seed = node.declare_parameter("seed", 1).value
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert (seed == 3) is applies


def test_a_node_programs_own_option_errors_are_one_line(capsys) -> None:
    from psp_ros.ros.runtime import node_parser

    parser = node_parser("psp-ros-players", "d", "")
    parser.add_argument("--unums", type=int)
    for argv, line in ((["--unums", "x"], "argument --unums: invalid int value: 'x'"),
                       (["--bogus"], "unrecognized arguments: --bogus (psp-ros-players "
                                     "--help lists the options)")):
        with pytest.raises(SystemExit) as exc:
            parser.parse_args(argv)
        assert exc.value.code == 2
        assert capsys.readouterr().err == f"psp-ros-players: error: {line}\n"


def _sections(tmp_path: Path, *texts: str) -> list:
    """``params_files`` of params files with ``texts``, one file each."""
    argv = ["player", "--ros-args"]
    for i, text in enumerate(texts):
        path = tmp_path / f"p{i}.yaml"
        path.write_text(text)
        argv += ["--params-file", str(path)]
    return params_files(argv)


@pytest.mark.parametrize(("texts", "namespace", "unum"), [
    # a dump of player_3: its section names it, in its namespace only
    (["/psp/player_3:\n  ros__parameters: {unum: 3, team: psp}\n"], "/psp", 3),
    (["/m2/player_3:\n  ros__parameters: {unum: 3}\n"], "/m2", 3),
    (["/m2/player_3:\n  ros__parameters: {unum: 3}\n"], "/psp", None),
    (["psp:\n  player_8:\n    ros__parameters: {seed: 2}\n"], "/psp", 8),
    (["/*/player_4:\n  ros__parameters: {seed: 2}\n"], "/m2", 4),
    # sections every player reads name none of them; a player's beside them does
    (["/**:\n  ros__parameters: {seed: 2}\n/psp/*:\n  ros__parameters: {seed: 2}\n"],
     "/psp", None),
    (["/**:\n  ros__parameters: {seed: 2}\n",
      "/psp/player_6:\n  ros__parameters: {team: psp}\n"], "/psp", 6),
    # another node's section, or the same player twice
    (["/psp/referee:\n  ros__parameters: {seed: 2}\n"], "/psp", None),
    (["/psp/player_2:\n  ros__parameters: {seed: 2}\n",
      "/psp/player_2:\n  ros__parameters: {team: psp}\n"], "/psp", 2),
])
def test_the_player_a_params_file_names(tmp_path: Path, texts: list[str], namespace: str,
                                        unum: int | None) -> None:
    assert unum_from_sections(_sections(tmp_path, *texts), namespace) == unum


@pytest.mark.parametrize(("texts", "words"), [
    (["/psp/player_3:\n  ros__parameters: {unum: 3}\n",
      "/psp/player_5:\n  ros__parameters: {unum: 5}\n"],
     "the params files have sections for 2 players in /psp (/psp/player_3, /psp/player_5): "
     "say which this node is with --unum N"),
    (["/psp/player_3:\n  ros__parameters: {unum: 5}\n"],
     "section /psp/player_3 gives unum 5: a player's section is named for its own unum"),
])
def test_a_params_file_that_names_no_one_player_is_refused(tmp_path: Path, texts: list[str],
                                                           words: str) -> None:
    with pytest.raises(NodeConfigError) as err:
        unum_from_sections(_sections(tmp_path, *texts), "/psp")
    assert words in str(err.value)
