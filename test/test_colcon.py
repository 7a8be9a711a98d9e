"""colcon builds both packages into a fresh workspace, and a node runs from its install
space (docs/install.md, "Installing into a ROS 2 workspace").

``colcon build --paths . msg_schemas``: psp_ros (ament_python, the top level) and
psp_ros_msgs (ament_cmake, msg_schemas/) go to ``build/``, ``install/`` and ``log/`` under
the test's tmp folder. The underlay is this venv (its ROS 2 wheels install an ament
prefix into it), as /opt/ros/kilted is on a full install. Then, in the environment of
``install/setup.sh``, the referee's console script under ``install/psp_ros/lib/psp_ros/``
answers ``--help`` and plays a 20-cycle lockstep match with one player started from the
install space too, its share files (config/, package.xml, launch/) found through
ament_index. colcon is installed from requirements-colcon.txt when missing (--no-deps: it
changes nothing requirements.lock pins).

The msgs build takes some 1-5 minutes on 2 cores; ``-m 'not system'`` skips it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PREFIX = Path(sys.prefix)  # the venv: the underlay of the workspace
BUILD_TIMEOUT = 1200.0  # s; a loaded 2-core machine took 289 s


def _ensure_colcon() -> None:
    needed = ("colcon_core", "colcon_ros", "colcon_cmake", "colcon_python_setup_py")
    if all(importlib.util.find_spec(m) is not None for m in needed):
        return
    subprocess.run([sys.executable, "-m", "pip", "install", "-qq", "--disable-pip-version-check",
                    "--no-deps", "-r", str(ROOT / "requirements-colcon.txt")], check=True,
                   timeout=600)
    importlib.invalidate_caches()


def _underlay_env() -> dict[str, str]:
    """The environment colcon builds in: the venv's ament prefix as the underlay."""
    env = dict(os.environ)
    env["PATH"] = f"{PREFIX / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["AMENT_PREFIX_PATH"] = str(PREFIX)
    env["CMAKE_PREFIX_PATH"] = str(PREFIX)
    for var in ("PYTHONPATH", "COLCON_PREFIX_PATH"):
        env.pop(var, None)
    return env


def _sourced(setup_sh: Path, env: dict[str, str]) -> dict[str, str]:
    """``env`` after ``. install/setup.sh`` (what a user's shell gets)."""
    out = subprocess.run(["sh", "-c", f'. "{setup_sh}" && env -0'], env=env, check=True,
                         capture_output=True, timeout=60).stdout.decode()
    return dict(line.split("=", 1) for line in out.split("\0") if "=" in line)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A workspace with both packages built and installed; removed afterwards."""
    _ensure_colcon()
    ws = tmp_path_factory.mktemp("colcon_ws")
    cmd = [sys.executable, "-m", "colcon", "--log-base", str(ws / "log"), "build",
           "--paths", str(ROOT), str(ROOT / "msg_schemas"),
           "--build-base", str(ws / "build"), "--install-base", str(ws / "install"),
           "--event-handlers", "console_direct-",
           "--cmake-args", "-DBUILD_TESTING=OFF", f"-DPython3_EXECUTABLE={sys.executable}"]
    try:
        done = subprocess.run(cmd, env=_underlay_env(), cwd=ws, capture_output=True,
                              text=True, timeout=BUILD_TIMEOUT)
        logs = "\n".join(p.read_text(errors="replace")[-3000:]
                         for p in (ws / "log").glob("latest_build/*/stdout_stderr.log"))
        assert done.returncode == 0, f"colcon build failed:\n{done.stdout}\n{done.stderr}\n{logs}"
        yield ws
    finally:
        shutil.rmtree(ws, ignore_errors=True)


@pytest.mark.system
def test_colcon_installs_both_packages(workspace: Path) -> None:
    install = workspace / "install"
    share = install / "psp_ros" / "share" / "psp_ros"
    for rel in ("package.xml", "config/match.yaml", "config/sim.yaml",
                "config/dds/fastdds_profiles.xml", "launch/match.launch.xml"):
        assert (share / rel).is_file(), f"install space lacks share/psp_ros/{rel}"
    index = install / "psp_ros" / "share" / "ament_index" / "resource_index" / "packages"
    assert (index / "psp_ros").is_file()
    for script in ("psp-ros", "psp-ros-referee", "psp-ros-player", "psp-ros-players",
                   "psp-ros-opponent"):
        assert os.access(install / "psp_ros" / "lib" / "psp_ros" / script, os.X_OK), script
    assert (install / "psp_ros_msgs" / "share" / "psp_ros_msgs" / "package.xml").is_file()


@pytest.mark.system
def test_a_match_from_the_install_space(workspace: Path, tmp_path: Path) -> None:
    install = workspace / "install"
    env = _sourced(install / "setup.sh", _underlay_env())
    env["ROS_DOMAIN_ID"] = os.environ["ROS_DOMAIN_ID"]  # the test's private domain
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    lib = install / "psp_ros" / "lib" / "psp_ros"

    # psp_ros, psp_ros_msgs and the share files come from the install space
    probe = ("import json, psp_ros, psp_ros_msgs\n"
             "from ament_index_python.packages import get_package_share_directory as share\n"
             "from psp_ros.config import config_dir\n"
             "print(json.dumps([psp_ros.__file__, psp_ros_msgs.__file__, share('psp_ros'),"
             " str(config_dir())]))")
    done = subprocess.run([sys.executable, "-c", probe], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    pkg, msgs, share, config = json.loads(done.stdout.splitlines()[-1])
    assert Path(pkg).is_relative_to(install / "psp_ros"), pkg
    assert Path(msgs).is_relative_to(install / "psp_ros_msgs"), msgs
    assert Path(share) == install / "psp_ros" / "share" / "psp_ros"
    assert Path(config) == Path(share) / "config"

    done = subprocess.run([str(lib / "psp-ros-referee"), "--help"], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "usage: psp-ros-referee" in done.stdout, done.stderr

    summary = tmp_path / "summary.json"
    referee = subprocess.Popen(
        [str(lib / "psp-ros-referee"), "--ros-args", "-p", "max_cycles:=20",
         "-p", "expect_opponent:=false", "-p", "left_unums:=[1]", "-p", "linger:=0.0",
         "-p", f"summary_path:={summary}"],
        env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    player = subprocess.Popen([str(lib / "psp-ros-player"), "--unum", "1"], env=env,
                              cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = referee.communicate(timeout=120)
        player_out, _ = player.communicate(timeout=60)
    finally:
        for proc in (referee, player):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert referee.returncode == 0, out
    assert player.returncode == 0, player_out
    result = json.loads(summary.read_text())
    assert result["time_over"] and result["cycles"] == 20, result
    assert result["misses"]["total"] == 0, result["misses"]


def test_config_dir_of_the_checkout() -> None:
    """The editable install (make setup) still reads the checkout's config/."""
    from psp_ros.config import config_dir

    assert config_dir() == ROOT / "config"
