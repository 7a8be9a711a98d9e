"""A node process puts itself under SCHED_BATCH when the launcher asks (Linux)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from psp_ros.ros.scheduling import SCHED_ENV, apply_scheduling

pytestmark = pytest.mark.skipif(not hasattr(os, "SCHED_BATCH"), reason="Linux policies")

# In a child process, so that this test process keeps its own policy.
PROBE = ("import os; from psp_ros.ros.scheduling import apply_scheduling; "
         "print(apply_scheduling(), os.sched_getscheduler(0) == os.SCHED_BATCH)")


@pytest.mark.parametrize(("value", "want"), [("batch", "batch True"), ("", "normal False"),
                                             ("normal", "normal False")])
def test_the_process_takes_the_policy_it_is_given(value: str, want: str) -> None:
    env = {**os.environ, SCHED_ENV: value}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert out.split() == want.split()


def test_threads_started_after_it_inherit_the_policy() -> None:
    # rclpy and Fast DDS start their threads after run_nodes has set the policy.
    probe = ("import os, threading; from psp_ros.ros.scheduling import apply_scheduling; "
             "apply_scheduling(); box = []; "
             "t = threading.Thread(target=lambda: box.append(os.sched_getscheduler(0))); "
             "t.start(); t.join(); print(box[0] == os.SCHED_BATCH)")
    env = {**os.environ, SCHED_ENV: "batch"}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert out.strip() == "True"


def test_threads_started_before_it_are_moved_too() -> None:
    # numpy's BLAS threads start when numpy is imported, before run_nodes runs.
    probe = ("import os, threading; ev = threading.Event(); "
             "t = threading.Thread(target=ev.wait); t.start(); "
             "from psp_ros.ros.scheduling import apply_scheduling; apply_scheduling(); "
             "tids = [int(x) for x in os.listdir('/proc/self/task')]; "
             "print(all(os.sched_getscheduler(x) == os.SCHED_BATCH for x in tids), len(tids)); "
             "ev.set(); t.join()")
    env = {**os.environ, SCHED_ENV: "batch"}
    out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                         text=True, timeout=60, check=True).stdout.split()
    assert out[0] == "True" and int(out[1]) >= 2


def test_without_the_variable_nothing_changes() -> None:
    before = os.sched_getscheduler(0)
    assert apply_scheduling({}) == "normal"
    assert os.sched_getscheduler(0) == before
