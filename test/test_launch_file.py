"""launch/match.launch.xml, without ``launch`` (not installable from PyPI): its nodes,
parameters and defaults are those of ``psp-ros launch config/match.yaml``.

The test reads the XML the way ros2 launch would for the few constructs the file uses:
``$(var NAME)``, ``$(eval "PYTHON")`` (after the ``var`` in it), ``$(find-pkg-share
psp_ros)`` (this checkout), ``<set_parameter>`` in an enclosing ``<group>``, a group's
``if`` condition, and each parameter value parsed as YAML (launch_ros does the same, so
``'...'`` keeps a string a string). Then it checks that

- every ``exec`` is a console script of setup.py, and the node it starts declares every
  parameter set (psp_ros.ros.node_params), with a value of the declared type, range and
  choices;
- every file named exists;
- every argument's default is config/match.yaml's value (or, where the file is silent,
  MatchLaunchConfig's, itself taken from the node records);
- with the defaults and with other arguments, the nodes and their parameters are those
  the launcher (psp_ros.launch.supervisor.Launcher) gives, but what needs its run folder
  (summary, final status, checkpoints, the recorder).
"""

from __future__ import annotations

import ast
import dataclasses
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml

from psp_ros.launch.config import MatchLaunchConfig, load_match_config
from psp_ros.ros.node_params import NodeParams, OpponentParams, PlayerParams, RefereeParams

ROOT = Path(__file__).resolve().parent.parent
LAUNCH_FILE = ROOT / "launch" / "match.launch.xml"
MATCH_YAML = ROOT / "config" / "match.yaml"

# The console script each node runs -> its parameter record (the scripts are
# psp_ros.ros.boot:referee/player/players/opponent).
RECORDS: dict[str, type[NodeParams]] = {
    "psp-ros-referee": RefereeParams,
    "psp-ros-player": PlayerParams,
    "psp-ros-players": PlayerParams,
    "psp-ros-opponent": OpponentParams,
}
# Parameters the launcher sets from its run folder; the launch file has none and leaves
# them at the nodes' defaults (no summary file, no final status, no checkpoints).
RUN_FOLDER_PARAMS = {"summary_path", "final_status_dir", "checkpoint_dir", "checkpoint_every",
                     "wait_for_recorder"}
# Launch arguments that are not keys of config/match.yaml.
NOT_MATCH_KEYS: set[str] = set()

_SUBST = re.compile(r"\$\((var|find-pkg-share|eval) ((?:[^$()]|\([^()]*\))*)\)")


def console_scripts() -> dict[str, str]:
    """setup.py's console scripts, name -> target (read with ast, setup.py is not run)."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values, strict=True):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    entries = ast.literal_eval(value)
                    return dict(tuple(p.strip() for p in e.split("=", 1)) for e in entries)
    raise AssertionError("setup.py has no console_scripts")


def substitute(text: str, args: dict[str, str]) -> str:
    """``text`` with its substitutions performed, innermost first."""
    while (m := _SUBST.search(text)) is not None:
        kind, body = m.group(1), m.group(2)
        if kind == "var":
            value = args[body]
        elif kind == "find-pkg-share":
            assert body == "psp_ros", f"find-pkg-share of another package: {body}"
            value = str(ROOT)  # the share folder's layout is the checkout's
        else:
            assert body.startswith('"') and body.endswith('"'), f"eval of {body!r}"
            value = str(eval(body[1:-1], {}))
        text = text[:m.start()] + value + text[m.end():]
    assert "$(" not in text, f"a substitution the test does not know: {text}"
    return text


@dataclass
class LaunchedNode:
    exec: str
    name: str
    namespace: str
    args: list[str]
    params: dict[str, Any] = field(default_factory=dict)
    remaps: dict[str, str] = field(default_factory=dict)


def resolved(params: dict[str, Any]) -> dict[str, Any]:
    """``params`` with their paths absolute (the launcher passes them resolved; a node
    started by ros2 launch resolves a relative one from the same working directory)."""
    return {k: str(Path(v).resolve()) if k in ("pool", "sim_config", "learning",
                                                "policy_in") and v else v
            for k, v in params.items()}


def truthy(text: str) -> bool:
    assert text.lower() in ("true", "false"), f"a condition of {text!r}"
    return text.lower() == "true"


def launched(overrides: dict[str, str] | None = None) -> list[LaunchedNode]:
    """The nodes the launch file starts with these arguments (the others: defaults)."""
    root = ET.parse(LAUNCH_FILE).getroot()
    args = {a.get("name"): a.get("default") for a in root.iter("arg")}
    unknown = set(overrides or {}) - set(args)
    assert not unknown, f"no such launch arguments: {unknown}"
    args.update(overrides or {})
    nodes: list[LaunchedNode] = []

    def walk(element: ET.Element, inherited: dict[str, Any]) -> None:
        params = dict(inherited)
        for child in element:
            for attr in ("if", "unless"):
                if child.get(attr) is not None and \
                        truthy(substitute(child.get(attr), args)) != (attr == "if"):
                    break
            else:
                if child.tag == "set_parameter":
                    params[child.get("name")] = yaml.safe_load(substitute(child.get("value"),
                                                                          args))
                elif child.tag == "group":
                    walk(child, params)
                elif child.tag == "node":
                    own = {p.get("name"): yaml.safe_load(substitute(p.get("value"), args))
                           for p in child.iter("param")}
                    remaps = {substitute(r.get("from"), args): substitute(r.get("to"), args)
                              for r in child.iter("remap")}
                    nodes.append(LaunchedNode(
                        child.get("exec"), substitute(child.get("name"), args),
                        substitute(child.get("namespace", ""), args),
                        substitute(child.get("args", ""), args).split(), {**params, **own},
                        remaps))

    walk(root, {})
    return nodes


def test_every_executable_is_a_console_script_of_a_known_node() -> None:
    scripts = console_scripts()
    for node in launched():
        assert node.exec in scripts, f"{node.name}: {node.exec} is not in setup.py"
        assert node.exec in RECORDS, f"{node.name}: which parameters does {node.exec} take?"
        role = RECORDS[node.exec].__name__.removesuffix("Params").lower()
        assert scripts[node.exec].startswith("psp_ros.ros.boot:"), scripts[node.exec]
        assert role in scripts[node.exec], (node.exec, scripts[node.exec])


@pytest.mark.parametrize("overrides", [
    {}, {"home": "psp", "away": "external", "seed": "4294967295", "mode": "realtime",
         "sim_config": "123", "max_cycles": "0", "opponent": "true"}])
def test_every_parameter_is_declared_with_a_valid_value(overrides: dict[str, str]) -> None:
    for node in launched(overrides):
        record = RECORDS[node.exec]
        for name, value in node.params.items():
            try:
                spec = record.spec(name)
            except KeyError:
                pytest.fail(f"{node.name}: {record.__name__} declares no parameter {name!r}")
            kind = type(spec.default)
            # as strict as rclpy: an int for a double parameter is refused at start-up
            ok = isinstance(value, kind) and (kind is bool or not isinstance(value, bool))
            assert ok, f"{node.name}: {name}={value!r} is not a {kind.__name__}"
            assert spec.contains(value), f"{node.name}: {name}={value!r} out of range"
            spec.validate(value)


def test_every_file_named_exists() -> None:
    text = LAUNCH_FILE.read_text()
    named = re.findall(r"\$\(find-pkg-share psp_ros\)/([^\"' ]+)", text)
    for rel in named:
        assert (ROOT / rel).exists(), rel
    launch_dir = ROOT / "launch"
    assert any(p.suffix == ".xml" for p in launch_dir.iterdir())
    assert 'share_tree("launch")' in (ROOT / "setup.py").read_text(), \
        "setup.py installs launch/ into share/psp_ros/launch"


def test_defaults_agree_with_match_yaml() -> None:
    root = ET.parse(LAUNCH_FILE).getroot()
    match = yaml.safe_load(MATCH_YAML.read_text())
    fields = {f.name: f for f in dataclasses.fields(MatchLaunchConfig)}
    defaults = MatchLaunchConfig()
    for arg in root.iter("arg"):
        name, raw = arg.get("name"), arg.get("default")
        default = yaml.safe_load(raw) if raw else raw  # as the node gets it
        assert arg.get("description"), f"argument {name} has no description"
        if name in NOT_MATCH_KEYS:
            continue
        assert name in fields, f"argument {name} is not a key of config/match.yaml"
        expected = match[name] if name in match else getattr(defaults, name)
        if expected is None:
            expected = ""  # null in match.yaml: the node's "" (config/ default)
        assert default == expected, f"argument {name}: {default!r}, match.yaml {expected!r}"


def test_namespace_is_the_matchs() -> None:
    from psp_ros.ros.topics import NAMESPACE

    assert {n.namespace for n in launched()} == {NAMESPACE}
    assert {n.namespace for n in launched({"namespace": "/m2"})} == {"/m2"}


def ros_remaps(argv: list[str]) -> dict[str, str]:
    """The ``-r FROM:=TO`` rules of a command line, as a mapping."""
    return dict(argv[i + 1].split(":=", 1) for i, a in enumerate(argv) if a == "-r")


@pytest.mark.parametrize("namespace", ["/psp", "/m2", "/lab/m3"])
def test_the_same_namespace_and_remaps_as_psp_ros_launch(namespace: str,
                                                          tmp_path: Path) -> None:
    """The launcher puts each node in the namespace with ``-r __ns:=``, as ros2 launch
    does with ``namespace=``; the referee's clock outside /psp goes to NS/clock."""
    from psp_ros.launch.supervisor import Launcher

    cfg = load_match_config(MATCH_YAML, namespace=namespace)
    launcher = Launcher(cfg, tmp_path / "run", status_stream=None)
    for node in launched({"namespace": namespace}):
        mine = ros_remaps(launcher.remaps(node.name))
        assert mine.pop("__ns") == node.namespace == namespace
        # ros2 launch applies a remap to itself as a no-op: the same as none
        assert {k: v for k, v in node.remaps.items() if k != v} == mine, node.name
    referee = next(n for n in launched({"namespace": namespace}) if n.name == "referee")
    assert referee.remaps["/clock"] == ("/clock" if namespace == "/psp"
                                        else f"{namespace}/clock")


@pytest.mark.parametrize("overrides", [
    {},
    {"home": "psp", "away": "opp_b", "seed": "7", "max_cycles": "1200",
     "lockstep_timeout": "5.0", "reset_trace": "false", "pool": "config/plans/pool45"},
    {"away": "external", "mode": "realtime", "cycle_period": "0.05"},
    {"opponent": "false"},
])
def test_the_same_nodes_and_parameters_as_psp_ros_launch(
        overrides: dict[str, str], tmp_path: Path) -> None:
    from psp_ros.launch.supervisor import Launcher

    values = {k: yaml.safe_load(v) for k, v in overrides.items()}
    cfg = load_match_config(MATCH_YAML, **values)
    launcher = Launcher(cfg, tmp_path / "run", status_stream=None)

    def expected(params: NodeParams) -> dict[str, Any]:
        out = params.as_params()
        for key in RUN_FOLDER_PARAMS & out.keys():
            out[key] = type(params).spec(key).default
        return resolved(out)

    def given(node: LaunchedNode) -> dict[str, Any]:
        record = RECORDS[node.exec]
        out = {s.name: s.default for s in record.specs()}
        out.update(node.params)
        return resolved(out)

    nodes = {n.name: n for n in launched(overrides)}
    players = [f"player_{u}" for u in cfg.players]
    opponent = cfg.opponent and cfg.away != "external"
    assert sorted(nodes) == sorted(["referee", *players, *(["opponent"] if opponent else [])])
    assert given(nodes["referee"]) == expected(launcher.referee_params())
    player = launcher.player_params()
    for u in cfg.players:
        node = nodes[f"player_{u}"]
        assert node.exec == "psp-ros-player" and node.args == ["--unum", str(u)]
        assert given(node) == expected(dataclasses.replace(player, unum=u))
    if opponent:
        assert given(nodes["opponent"]) == expected(launcher.opponent_params(cfg.away))


def test_install_notes_list_every_argument_with_its_default() -> None:
    """docs/install.md's table of arguments: each one, with the launch file's default."""
    rows = dict(re.findall(r"^\| `(\w+)` \| (`[^`]*`|empty) \|", (ROOT / "docs" / "install.md")
                           .read_text(), re.M))
    root = ET.parse(LAUNCH_FILE).getroot()
    args = {a.get("name"): a.get("default") for a in root.iter("arg")}
    assert set(rows) >= set(args), f"docs/install.md lacks {sorted(set(args) - set(rows))}"
    for name, default in args.items():
        assert rows[name] == (f"`{default}`" if default else "empty"), \
            f"docs/install.md: {name} defaults to {default!r}, not {rows[name]}"
