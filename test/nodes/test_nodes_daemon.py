"""The graph daemon (psp_ros.cli.daemon): the served verbs give what the direct path
gives, it is controlled by ``psp-ros daemon``, it ends by itself when idle, and every
graph verb ends within its documented bound across a match's start and end."""

from __future__ import annotations

import subprocess
import threading
import time
from collections.abc import Callable

import pytest
from nodes_harness import python_module, wait_for

from psp_ros.cli import daemon
from psp_ros.cli.topic import verb_bound
from psp_ros.launch.processes import pid_alive


def cli(env: dict[str, str], *args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run(python_module("psp_ros.cli.main", *args), env=env,
                          capture_output=True, text=True, timeout=timeout)


def kicked_off(run_dir) -> bool:
    log = run_dir / "referee.log"
    return log.exists() and "kick-off" in log.read_text()


@pytest.mark.ros
def test_the_daemon_answers_as_the_direct_path_and_is_controlled(
        launch: Callable, ros_env: dict[str, str]) -> None:
    off = cli(ros_env, "daemon", "status")
    assert off.returncode == 1 and "not running" in off.stdout
    _, run_dir = launch(max_cycles=0, players_per_process=11, seed=3)
    wait_for(lambda: kicked_off(run_dir), 90, what="kick-off")

    first = cli(ros_env, "node", "list")  # starts the daemon
    assert first.returncode == 0, first.stderr
    running = daemon.status(ros_env)
    assert running is not None and running["requests"] == 1
    on = cli(ros_env, "daemon", "status")
    assert on.returncode == 0 and f"pid {running['pid']}" in on.stdout

    expected = {"/psp/referee", "/psp/launcher", "/psp/opponent",
                *(f"/psp/player_{u}" for u in range(1, 12))}
    for args in (("node", "list"), ("topic", "list", "-t"), ("param", "get", "referee", "seed"),
                 ("param", "list", "player_4"), ("topic", "info", "/psp/world_state")):
        served = cli(ros_env, *args)
        direct = cli(ros_env, *args, "--no-daemon")
        assert (served.returncode, served.stdout) == (direct.returncode, direct.stdout), args
        assert served.returncode == 0, served.stderr
    assert set(cli(ros_env, "node", "list").stdout.split()) == expected
    assert cli(ros_env, "param", "get", "referee", "seed").stdout == "Integer value is: 3\n"
    info = cli(ros_env, "node", "info", "referee")
    assert info.returncode == 0 and "/psp/world_state: psp_ros_msgs/msg/WorldState" \
        in info.stdout
    # Hidden from node list, as the direct path's own node is.
    assert not [n for n in cli(ros_env, "node", "list", "-a").stdout.split()
                if n.startswith("/_psp_ros_daemon")]

    missing = cli(ros_env, "node", "info", "refere")
    assert missing.returncode == 1
    assert "no node /psp/refere on the graph. Did you mean /psp/referee?" in missing.stderr
    usage = cli(ros_env, "topic", "list", "--bogus")  # refused before the daemon is asked
    assert usage.returncode == 2 and "unrecognized arguments: --bogus" in usage.stderr
    assert daemon.status(ros_env)["requests"] == 11  # every served call above, but --no-daemon

    stopped = cli(ros_env, "daemon", "stop")
    assert stopped.returncode == 0 and f"stopped (pid {running['pid']})" in stopped.stdout
    assert daemon.status(ros_env) is None
    assert not daemon.socket_path(ros_env).exists()
    again = cli(ros_env, "daemon", "stop")
    assert again.returncode == 0 and "not running" in again.stdout


@pytest.mark.ros
def test_an_idle_daemon_ends_by_itself(ros_env: dict[str, str]) -> None:
    env = {**ros_env, daemon.IDLE_ENV: "2"}
    started = cli(env, "daemon", "start")
    assert started.returncode == 0 and "started" in started.stdout, started.stderr
    pid = daemon.status(env)["pid"]
    assert " of 2, " in started.stdout, started.stdout  # its idle limit
    wait_for(lambda: daemon.status(env) is None, 60, what="the idle daemon's end")
    wait_for(lambda: not pid_alive(pid), 30, what=f"daemon process {pid} to exit")
    assert not daemon.socket_path(env).exists()


@pytest.mark.ros
def test_two_callers_at_once_start_one_daemon(ros_env: dict[str, str]) -> None:
    procs = [subprocess.Popen(python_module("psp_ros.cli.main", "topic", "list"),
                              env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(3)]
    for proc in procs:
        out, err = proc.communicate(timeout=90)
        assert proc.returncode == 0, err
        assert "/parameter_events" in out.split(), out  # every node's, the daemon's too
    found = daemon.status(ros_env)
    assert found is not None and found["requests"] == 3
    daemons = subprocess.run(["pgrep", "-f", "psp_ros.cli.daemon_server"],
                             capture_output=True, text=True).stdout.split()
    domain = f"ROS_DOMAIN_ID={ros_env['ROS_DOMAIN_ID']}"
    mine = [pid for pid in daemons if _environ_has(pid, domain)]
    assert mine == [str(found["pid"])]


def _environ_has(pid: str, entry: str) -> bool:
    try:
        with open(f"/proc/{pid}/environ", "rb") as f:
            return entry.encode() in f.read().split(b"\0")
    except OSError:
        return False


VERBS = [
    ("topic", "list"), ("topic", "info", "/psp/world_state"), ("node", "list"),
    ("node", "info", "referee", "--timeout", "3"),
    ("param", "get", "referee", "seed", "--timeout", "3"),
]


@pytest.mark.ros
def test_every_graph_verb_ends_within_its_bound_across_a_match(
        launch: Callable, ros_env: dict[str, str]) -> None:
    """Each verb, many times, with the daemon and without it, before the match, while it
    starts, plays and ends, and after: every run ends in time, with 0 or 1."""
    runs: list[tuple[tuple[str, ...], int, float, float]] = []
    stop = threading.Event()
    failures: list[str] = []

    def keep_asking(direct: bool) -> None:
        i = 0
        while not stop.is_set():
            args = VERBS[i % len(VERBS)] + (("--no-daemon",) if direct else ())
            i += 1
            bound = verb_bound(args)
            began = time.monotonic()
            try:
                result = cli(ros_env, *args, timeout=bound + 30)
            except subprocess.TimeoutExpired:
                failures.append(f"psp-ros {' '.join(args)} still ran after {bound + 30:g} s")
                continue
            took = time.monotonic() - began
            runs.append((args, result.returncode, took, bound))
            if result.returncode not in (0, 1) or "Traceback" in result.stderr:
                failures.append(f"psp-ros {' '.join(args)}: exit {result.returncode}: "
                                f"{result.stderr[-2000:]}")

    askers = [threading.Thread(target=keep_asking, args=(direct,)) for direct in (False, True)]
    for t in askers:
        t.start()
    try:
        time.sleep(0.5)
        match, run_dir = launch(max_cycles=4000, players_per_process=11)
        wait_for(lambda: kicked_off(run_dir), 90, what="kick-off")
        assert match.wait(timeout=300) == 0, match.output()[-3000:]
        ended = len(runs)
        # After the match's end, and each verb at least once on the slow direct path.
        wait_for(lambda: len(runs) >= ended + 2 * len(VERBS)
                 and sum("--no-daemon" in r[0] for r in runs) >= len(VERBS), 300,
                 what="the verbs after the match's end, and every verb without the daemon")
    finally:
        stop.set()
        for t in askers:
            t.join(timeout=200)
    assert not failures, "\n".join(failures)
    late = [f"psp-ros {' '.join(a)}: {took:.1f} s (bound {bound:g} s)"
            for a, _, took, bound in runs if took > bound]
    assert not late, "\n".join(late)
    served = [r for r in runs if "--no-daemon" not in r[0]]
    assert len(served) >= 3 * len(VERBS) and len(runs) - len(served) >= len(VERBS)
    assert {r[1] for r in served if r[0][:2] == ("node", "info")} == {0, 1}  # before/after
