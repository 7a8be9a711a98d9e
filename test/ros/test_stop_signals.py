"""A node process told to stop ends, even when its teardown never completes; a stop
during its start-up is quiet.

The processes here import ``psp_ros.ros.runtime`` (rclpy) but join no ROS graph: what
is tested is the signal handling around the nodes, with a stand-in node whose
shutdown hangs.
"""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import time
from collections.abc import Iterator

import pytest

# A "node" whose process never gets past its teardown once asked to finish.
_HANGING = """
import sys, time
from psp_ros.ros.runtime import stop_on_signals

class Node:
    def finish(self, code):
        print("finishing", code, flush=True)

stop_on_signals([Node()], grace_s=float(sys.argv[1]))
print("ready", flush=True)
while True:
    time.sleep(0.05)
"""


@contextlib.contextmanager
def _started(script: str, *args: str, marker: str = "ready"
             ) -> Iterator[subprocess.Popen[str]]:
    """``python -c script args``, once it has printed ``marker``; killed at the end."""
    proc = subprocess.Popen([sys.executable, "-c", script, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        if line != f"{marker}\n":
            proc.kill()
            pytest.fail(f"helper did not start: {line!r} {proc.communicate()[1]}")
        yield proc
    finally:
        proc.kill()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_stop_that_hangs_ends_after_the_grace(sig: signal.Signals) -> None:
    with _started(_HANGING, "1.0") as proc:
        started = time.monotonic()
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
        waited = time.monotonic() - started
    assert out == "finishing 0\n"  # the nodes were asked to finish first
    assert proc.returncode == -signal.SIGALRM, err
    assert waited >= 0.9  # it was given its grace


def test_a_second_ctrl_c_ends_at_once() -> None:
    with _started(_HANGING, "600") as proc:
        proc.send_signal(signal.SIGINT)
        assert proc.stdout is not None
        assert proc.stdout.readline() == "finishing 0\n"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    assert proc.returncode == 128 + signal.SIGINT, err
    assert out == "" and err == ""


def test_a_sigterm_after_the_sigint_leaves_the_teardown_its_grace() -> None:
    """The launcher's escalation: SIGINT, then SIGTERM; the node is still given the
    rest of its grace (then the launcher's SIGKILL, or the alarm, ends it)."""
    with _started(_HANGING, "2.0") as proc:
        started = time.monotonic()
        proc.send_signal(signal.SIGINT)
        assert proc.stdout is not None
        assert proc.stdout.readline() == "finishing 0\n"
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=20)
        waited = time.monotonic() - started
    assert proc.returncode == -signal.SIGALRM, err
    assert waited >= 1.9
    assert out == ""  # asked to finish once


# Stand-ins for a node program's start-up: the imports and rclpy.init, which
# ``run_nodes`` has not yet guarded.
_STARTING = """
import sys, time
from psp_ros.ros.boot import quiet_early_stops

quiet_early_stops()
print("ready", flush=True)
while True:
    time.sleep(0.05)
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_stop_during_start_up_is_quiet(sig: signal.Signals) -> None:
    with _started(_STARTING) as proc:
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
    assert proc.returncode == 128 + sig
    assert out == "" and err == ""  # no KeyboardInterrupt traceback


def test_a_node_program_stopped_while_it_imports_prints_no_traceback() -> None:
    """The real thing: SIGINT before ``python -m psp_ros.ros.player_node`` has
    finished importing rclpy (about a second on this machine)."""
    proc = subprocess.Popen([sys.executable, "-m", "psp_ros.ros.player_node", "--unum", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
    finally:
        proc.kill()
    if "ready" in out:
        pytest.skip("the node started within 0.2 s: nothing was left to interrupt")
    if "Traceback" in out and "player_node.py" not in out:
        pytest.skip("SIGINT came before the module ran (a loaded machine): too early to tell")
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out
    assert proc.returncode == 128 + signal.SIGINT


# A node program stopped while its nodes are built (rclpy is up: a DDS participant).
_BUILDING = """
import sys, time
from psp_ros.ros.runtime import PspNode, run_nodes

class Node(PspNode):
    def on_shutdown(self):
        print("shut down", flush=True)

def build():
    print("building", flush=True)
    time.sleep(1.5)
    return [Node("stop_test")]

sys.exit(run_nodes("stop-test", build, ["stop-test"]))
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_stop_while_the_nodes_are_built_waits_for_them_and_tears_down(sig) -> None:
    with _started(_BUILDING, marker="building") as proc:
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert out == "shut down\n"  # the normal teardown ran, once the node existed
    assert "Traceback" not in err


# A process whose middleware teardown hangs after its work is done (the outputs written).
_TEARDOWN_HANGS = """
import sys, time
from psp_ros.ros.runtime import teardown_guard

with teardown_guard("psp-ros-player", lambda: 0, seconds=float(sys.argv[1])):
    print("ready", flush=True)
    while True:  # a destroy_node that never returns
        time.sleep(0.05)
"""

_TEARDOWN_RETURNS = """
from psp_ros.ros.runtime import teardown_guard

with teardown_guard("psp-ros-player", lambda: 3, seconds=0.5):
    print("ready", flush=True)
import time
time.sleep(1.5)  # past both deadlines: cancelled, nothing fires
print("done", flush=True)
"""


def test_a_teardown_that_hangs_ends_the_process_with_the_nodes_code() -> None:
    with _started(_TEARDOWN_HANGS, "0.5") as proc:
        out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert err == ("psp-ros-player: the middleware's teardown still runs after 0.5 s: "
                   "exiting without it\n")
    with _started(_TEARDOWN_RETURNS) as proc:
        out, err = proc.communicate(timeout=20)
    assert (proc.returncode, out, err) == (0, "done\n", "")
