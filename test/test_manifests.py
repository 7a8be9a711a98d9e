"""The manifests declare what psp_ros imports: package.xml (for rosdep) and setup.py's
install_requires (for pip) against the imports of psp_ros/.

Every top-level module psp_ros/ imports (anywhere in a file, lazy imports too), but the
standard library and psp_ros itself, must be in DEPENDENCIES below, and each entry must
be declared: a Python library in install_requires and, by its rosdep key, in package.xml
(or, where rosdistro has no key, named in a package.xml comment and in
docs/install.md with its pip command); a ROS 2 package in package.xml by its name, and
on the make path in requirements.lock (its ``ros-*`` wheel) or, for psp_ros_msgs, in
msg_schemas/. Every dependency declared must be imported or listed in RUN_TIME_ONLY
with the reason.

The rosdep keys were looked up in ros/rosdistro (rosdep/python.yaml, rosdep/base.yaml,
kilted/distribution.yaml at 8468e88, 2026-08-22). With PSP_ROS_ROSDISTRO set to a
checkout of ros/rosdistro, test_rosdep_keys_exist_in_rosdistro checks them again.
"""

from __future__ import annotations

import ast
import os
import re
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "psp_ros"


@dataclass(frozen=True)
class Dependency:
    """How an imported module is declared: ``pip`` is its install_requires name (None
    for a ROS 2 package), ``rosdep`` its package.xml key (None: rosdistro has none)."""

    pip: str | None
    rosdep: str | None


def ros_package(name: str) -> Dependency:
    """A ROS 2 package: imported, named in package.xml and resolved by rosdep by its name."""
    return Dependency(None, name)


# import name -> how it is declared
DEPENDENCIES: dict[str, Dependency] = {
    "numpy": Dependency("numpy", "python3-numpy"),
    "numba": Dependency("numba", "python3-numba"),
    "yaml": Dependency("pyyaml", "python3-yaml"),
    "matplotlib": Dependency("matplotlib", "python3-matplotlib"),
    "tqdm": Dependency("tqdm", "python3-tqdm"),
    "rosbags": Dependency("rosbags", "python3-rosbags-pip"),
    "gymnasium": Dependency("gymnasium", "python3-gymnasium-pip"),
    "websockets": Dependency("websockets", "python3-websockets"),
    "pymunk": Dependency("pymunk", None),  # no rosdep key: pip
    "pettingzoo": Dependency("pettingzoo", None),  # no rosdep key: pip
    **{name: ros_package(name) for name in (
        "rclpy", "rcl_interfaces", "ament_index_python", "std_msgs", "builtin_interfaces",
        "rosgraph_msgs", "diagnostic_msgs", "visualization_msgs", "geometry_msgs",
        "psp_ros_msgs")},
}
# Modules of an optional extra (``pip install '.[EXTRA]'``): imported only where the
# feature is used, declared in setup.py's extras_require, pinned in requirements.lock
# (so the tests run them), and not in package.xml. import name -> (extra, distribution)
OPTIONAL: dict[str, tuple[str, str]] = {
    "supersuit": ("rl", "supersuit"),  # psp-ros bench env's vector env, examples/
}
# package.xml dependencies that nothing in psp_ros/ imports, and why they are there
RUN_TIME_ONLY = {
    "rmw_fastrtps_cpp": "the RMW the nodes' transport settings and config/dds are for",
    "ros2launch": "ros2 launch psp_ros match.launch.xml",
    "launch_ros": "the <node> actions of launch/match.launch.xml",
    "launch_xml": "the XML front end of launch/match.launch.xml",
    "python3-pytest": "test_depend: the test suite",
    "python3-hypothesis": "test_depend: the property tests",
}


def imported_modules() -> dict[str, set[str]]:
    """Top-level third-party modules imported by psp_ros/ -> the files importing them."""
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / PACKAGE).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top != PACKAGE:
                    found.setdefault(top, set()).add(str(path.relative_to(ROOT)))
    return found


def package_xml_dependencies() -> dict[str, str]:
    """package.xml's dependency keys -> their tag (exec_depend, test_depend, ...)."""
    root = ET.parse(ROOT / "package.xml").getroot()
    return {e.text.strip(): e.tag for e in root if e.tag.endswith("depend") and e.text}


def package_xml_comments() -> str:
    return " ".join(re.findall(r"<!--(.*?)-->", (ROOT / "package.xml").read_text(), re.S))


def install_requires() -> set[str]:
    """setup.py's install_requires, by distribution name (no versions), lower case."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "install_requires":
            return {re.split(r"[<>=!~; \[]", r, maxsplit=1)[0].lower()
                    for r in ast.literal_eval(node.value)}
    raise AssertionError("setup.py has no install_requires")


def extras_require() -> dict[str, set[str]]:
    """setup.py's extras_require, extra -> distribution names (no versions), lower case."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "extras_require":
            return {extra: {re.split(r"[<>=!~; \[]", r, maxsplit=1)[0].lower() for r in reqs}
                    for extra, reqs in ast.literal_eval(node.value).items()}
    return {}


def locked() -> set[str]:
    """The distributions pinned in requirements.lock, lower case."""
    lines = (ROOT / "requirements.lock").read_text().splitlines()
    return {line.split("==")[0].strip().lower() for line in lines
            if line.strip() and not line.startswith("#")}


def test_every_import_is_in_the_mapping() -> None:
    unknown = {name: sorted(files) for name, files in imported_modules().items()
               if name not in DEPENDENCIES and name not in OPTIONAL}
    assert not unknown, (
        f"psp_ros/ imports modules no manifest declares: {unknown}; add each to "
        f"setup.py's install_requires and package.xml (a rosdep key of rosdistro), then "
        f"to DEPENDENCIES here")


def test_every_import_is_declared_in_package_xml() -> None:
    declared = package_xml_dependencies()
    comments = package_xml_comments()
    for name in imported_modules():
        if name in OPTIONAL:
            continue  # pip only: setup.py's extras_require
        dep = DEPENDENCIES[name]
        if dep.rosdep is None:
            assert dep.pip in comments, f"package.xml: say that {dep.pip} has no rosdep key"
        else:
            assert declared.get(dep.rosdep) == "exec_depend", \
                f"package.xml: <exec_depend>{dep.rosdep}</exec_depend> (imported as {name})"


def test_every_import_is_declared_for_pip() -> None:
    requires, lock = install_requires(), locked()
    msg_package = ET.parse(ROOT / "msg_schemas" / "package.xml").getroot().findtext("name")
    extras = extras_require()
    for name in imported_modules():
        if name in OPTIONAL:
            extra, dist = OPTIONAL[name]
            assert dist in extras.get(extra, set()), \
                f"setup.py extras_require[{extra!r}]: add {dist!r} ({name})"
            assert dist not in requires, f"{dist} is optional: not in install_requires"
            assert dist in lock, f"requirements.lock: pin {dist} (so the tests run it)"
            continue
        dep = DEPENDENCIES[name]
        if dep.pip is not None:
            assert dep.pip in requires, f"setup.py install_requires: add {dep.pip!r} ({name})"
            assert dep.pip in lock, f"requirements.lock: pin {dep.pip}"
        elif name == msg_package:
            continue  # built from msg_schemas/ (make setup, or colcon)
        else:
            wheel = "ros-" + name.replace("_", "-")
            assert wheel in lock, f"requirements.lock: pin {wheel} (the ROS 2 package {name})"


def test_every_declared_dependency_is_used_or_explained() -> None:
    imported = imported_modules()
    by_rosdep = {d.rosdep: n for n, d in DEPENDENCIES.items() if d.rosdep}
    by_pip = {d.pip: n for n, d in DEPENDENCIES.items() if d.pip}
    for key in package_xml_dependencies():
        assert by_rosdep.get(key) in imported or key in RUN_TIME_ONLY, \
            f"package.xml declares {key}, which psp_ros/ does not import: drop it, or say " \
            f"why in RUN_TIME_ONLY"
    for req in install_requires():
        assert by_pip.get(req) in imported, \
            f"install_requires has {req}, which psp_ros/ does not import"
    stale = (set(DEPENDENCIES) | set(OPTIONAL)) - set(imported)
    assert not stale, f"DEPENDENCIES lists modules nothing imports: {sorted(stale)}"
    optional = {dist for reqs in extras_require().values() for dist in reqs}
    assert optional == {dist for _, dist in OPTIONAL.values()}, \
        "every extras_require entry is an OPTIONAL import here, and the other way round"
    stale = set(RUN_TIME_ONLY) - set(package_xml_dependencies())
    assert not stale, f"RUN_TIME_ONLY lists what package.xml does not declare: {stale}"


def test_packages_without_a_rosdep_key_have_install_notes() -> None:
    notes = (ROOT / "docs" / "install.md").read_text()
    for dep in DEPENDENCIES.values():
        if dep.rosdep is None:
            assert re.search(rf"pip install [^\n`]*\b{dep.pip}\b", notes), \
                f"docs/install.md: how to install {dep.pip} with pip"


@pytest.mark.skipif("PSP_ROS_ROSDISTRO" not in os.environ,
                    reason="PSP_ROS_ROSDISTRO (a checkout of ros/rosdistro) is not set")
def test_rosdep_keys_exist_in_rosdistro() -> None:
    rosdistro = Path(os.environ["PSP_ROS_ROSDISTRO"])
    keys: set[str] = set()
    for name in ("base.yaml", "python.yaml"):
        keys |= set(yaml.safe_load((rosdistro / "rosdep" / name).read_text()))
    distro = yaml.safe_load((rosdistro / os.environ.get("ROS_DISTRO", "kilted") /
                             "distribution.yaml").read_text())
    packages = {p for name, repo in distro["repositories"].items() if "release" in repo
                for p in repo["release"].get("packages", [name])}
    workspace = {ET.parse(ROOT / "msg_schemas" / "package.xml").getroot().findtext("name")}
    missing = [k for k in package_xml_dependencies()
               if k not in keys and k not in packages and k not in workspace]
    assert not missing, f"no rosdep key in rosdistro for {missing}"
