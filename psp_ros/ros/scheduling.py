"""The Linux scheduling policy of a node process: SCHED_BATCH for the nodes the referee wakes.

Publishing a cycle, the referee wakes every node that reads it, one datagram after
another. A woken node under the normal policy may preempt the referee before it has
sent the cycle to the rest, and then they all wait for it. A SCHED_BATCH task never
preempts on waking up: it runs on a free core, or when the running task blocks or its
slice ends. Any user may choose it for their own processes. The launcher asks it of
the player and opponent processes (``node_scheduling`` in the match file) through
``PSP_ROS_SCHED``; the referee keeps the normal policy. Scheduling changes when a node
computes, never what: a lockstep match is the same either way.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

SCHED_ENV = "PSP_ROS_SCHED"  # "batch": the process puts itself under SCHED_BATCH


def apply_scheduling(env: Mapping[str, str] | None = None) -> str:
    """Put this process under SCHED_BATCH if ``env`` (default: this process's) has
    ``PSP_ROS_SCHED=batch``; returns the policy in force, "batch" or "normal".

    Every thread of the process is moved (numpy's BLAS starts some at import), and
    threads started later (rclpy's, Fast DDS's) inherit the policy. Where the policy
    does not exist (not Linux) nothing changes.
    """
    env = os.environ if env is None else env
    if env.get(SCHED_ENV, "") != "batch" or not hasattr(os, "SCHED_BATCH"):
        return "normal"
    try:
        threads = [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        threads = [0]  # no /proc: this thread, and those it starts
    try:
        for tid in threads:
            os.sched_setscheduler(tid, os.SCHED_BATCH, os.sched_param(0))
    except OSError:
        return "normal"
    return "batch"
