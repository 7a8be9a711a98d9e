"""Two network namespaces joined by a veth pair: two "hosts" on one machine, as root.

``psp-ros bench network`` and ``test/nodes/test_nodes_multihost.py`` run the referee and
the opponent in one namespace and the players in the other, so that every world state
and every command crosses a real network stack (the veth link), with DDS discovery by
multicast (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``). ``tc netem`` is missing in the
kernels this runs on, so loss is injected with nftables instead.

What ``netns_pair()`` makes, and removes on the way out whatever happens:

- namespaces ``psp_ns_<pid>_<k>_a`` and ``..._b`` (``<pid>`` is this process's, so that
  ``sweep_leftovers()`` can tell a dead owner's namespaces from a live one's);
- a veth pair ``pv<pid>x<k>a`` / ``..b`` with one end in each, addressed ``.1`` and
  ``.2`` in a private ``10.213.X.0/24`` that no route of this host uses;
- ``lo`` up in both, and the multicast route ``224.0.0.0/4 dev VETH`` on both sides
  (SPDP's announcements go to 239.255.0.1, and a namespace has no default route);
- with ``set_loss()``, an nftables table ``inet psp_loss`` in namespace ``b`` that drops
  the given per-mille of UDP datagrams at random on the veth, in the **input and the
  output** hooks. Every datagram that crosses the link passes exactly one of the two in
  ``b`` (it leaves ``b`` or it enters it), so each datagram in either direction is lost
  with that probability, once; traffic on ``lo`` inside a namespace is not touched.
  The rules count what they drop (``dropped()``), so a caller can check that loss was
  really applied.

Deleting a namespace deletes the veth end in it, and with it its peer, and its nftables
tables: removing the two namespaces removes everything. Nothing here imports ROS.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from psp_ros.launch.processes import pid_alive

PREFIX = "psp_ns_"
_NAME = re.compile(rf"^{PREFIX}(\d+)_(\d+)_[ab]$")
_counter = itertools.count()
LOSS_TABLE = "psp_loss"
_IP_TIMEOUT_S = 20.0


class NetnsError(RuntimeError):
    """A command that sets the namespaces up failed (its stderr in the message)."""


def _run(argv: Sequence[str], check: bool = True) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(list(argv), capture_output=True, text=True, timeout=_IP_TIMEOUT_S)
    if check and proc.returncode != 0:
        raise NetnsError(f"{' '.join(argv)}: {(proc.stderr or proc.stdout).strip()}")
    return proc


def unavailable_reason(loss: bool = False) -> str | None:
    """Why namespaces cannot be made here (one line), or None if they can.

    ``loss``: nftables is needed too. The probe makes and deletes a namespace, since
    root in a container may still lack the capability.
    """
    if os.geteuid() != 0:
        return "network namespaces need root"
    if shutil.which("ip") is None:
        return "no `ip` command (Debian: apt-get install iproute2)"
    if loss and shutil.which("nft") is None:
        return "no `nft` command (Debian: apt-get install nftables)"
    probe = f"{PREFIX}{os.getpid()}_probe"
    try:
        made = _run(["ip", "netns", "add", probe], check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"`ip netns add` failed: {exc}"
    if made.returncode != 0:
        return f"`ip netns add` failed: {made.stderr.strip()}"
    _run(["ip", "netns", "del", probe], check=False)
    return None


def namespaces() -> list[str]:
    """The names of this machine's network namespaces (``ip netns list``)."""
    out = _run(["ip", "netns", "list"], check=False).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip()]


def sweep_leftovers() -> list[str]:
    """Delete the namespaces this module made for a process that is gone (killed before
    its clean-up ran); the names deleted. A live owner's are left alone."""
    gone = []
    for name in namespaces():
        m = _NAME.match(name) or re.match(rf"^{PREFIX}(\d+)_probe$", name)
        if m and not pid_alive(int(m.group(1))):
            _run(["ip", "netns", "del", name], check=False)
            gone.append(name)
    return gone


def _used_subnets() -> set[int]:
    """The third octets X of the 10.213.X.0/24 networks this host's routes touch."""
    out = _run(["ip", "-4", "route", "show", "table", "all"], check=False).stdout
    out += _run(["ip", "-4", "-o", "addr", "show"], check=False).stdout
    return {int(x) for x in re.findall(r"\b10\.213\.(\d+)\.", out)}


def _free_subnet(salt: int) -> str:
    used = _used_subnets()
    for k in range(254):
        x = 1 + (salt + k) % 254
        if x not in used:
            return f"10.213.{x}"
    raise NetnsError("no free 10.213.X.0/24 network for the veth pair")


@dataclass(frozen=True)
class NetnsPair:
    """Two namespaces ``a`` and ``b`` joined by veths ``veth_a``/``veth_b``."""

    a: str
    b: str
    veth_a: str
    veth_b: str
    addr_a: str
    addr_b: str

    def exec_argv(self, ns: str, argv: Sequence[str]) -> list[str]:
        """``argv`` run in namespace ``ns`` (``ip netns exec`` execs it: same pid)."""
        return ["ip", "netns", "exec", ns, *argv]

    def set_loss(self, permille: int) -> None:
        """Drop ``permille``/1000 of the UDP datagrams crossing the link, at random, in
        namespace ``b`` (both directions; 0: remove the rules)."""
        if not 0 <= permille <= 1000:
            raise ValueError(f"loss {permille} per mille: expected 0..1000")
        in_b = ["ip", "netns", "exec", self.b, "nft"]
        _run([*in_b, "delete", "table", "inet", LOSS_TABLE], check=False)
        if permille == 0:
            return
        chance = "" if permille == 1000 else f"numgen random mod 1000 < {permille} "
        rule = f"meta l4proto udp {chance}counter drop"
        script = (f"table inet {LOSS_TABLE} {{\n"
                  f"  chain input {{ type filter hook input priority 0; policy accept;\n"
                  f"    iifname \"{self.veth_b}\" {rule}\n  }}\n"
                  f"  chain output {{ type filter hook output priority 0; policy accept;\n"
                  f"    oifname \"{self.veth_b}\" {rule}\n  }}\n}}\n")
        proc = subprocess.run([*in_b, "-f", "-"], input=script, capture_output=True,
                              text=True, timeout=_IP_TIMEOUT_S)
        if proc.returncode != 0:
            raise NetnsError(f"nft in {self.b}: {proc.stderr.strip()}")

    def dropped(self) -> int:
        """UDP datagrams the loss rules have dropped so far (0 with no rules)."""
        proc = _run(["ip", "netns", "exec", self.b, "nft", "-j", "list", "table", "inet",
                     LOSS_TABLE], check=False)
        if proc.returncode != 0:
            return 0
        total = 0
        for item in json.loads(proc.stdout).get("nftables", []):
            for expr in item.get("rule", {}).get("expr", []):
                if "counter" in expr:
                    total += int(expr["counter"]["packets"])
        return total

    def link_packets(self) -> dict[str, int]:
        """Packets sent and received on ``b``'s veth end (what crossed the link)."""
        out = {}
        for what in ("rx_packets", "tx_packets"):
            proc = _run(["ip", "netns", "exec", self.b, "cat",
                         f"/sys/class/net/{self.veth_b}/statistics/{what}"], check=False)
            out[what] = int(proc.stdout.strip() or 0)
        return out


def multihost_env(base: Mapping[str, str]) -> dict[str, str]:
    """``base`` with what a process needs to find its peers in the other namespace:
    discovery beyond localhost (multicast on the subnet) and DDS over UDP only. Shared
    memory would otherwise carry the data between two namespaces of one machine
    (``/dev/shm`` is shared) and nothing would cross the link."""
    env = dict(base)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
    env["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
    for var in ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS"):
        env.pop(var, None)
    return env


@contextlib.contextmanager
def netns_pair() -> Iterator[NetnsPair]:
    """Make two namespaces joined by a veth pair (the module's docstring); remove them
    on the way out, also when the set-up itself fails halfway."""
    sweep_leftovers()
    pid, k = os.getpid(), next(_counter)
    net = _free_subnet(pid * 7 + k)
    pair = NetnsPair(a=f"{PREFIX}{pid}_{k}_a", b=f"{PREFIX}{pid}_{k}_b",
                     veth_a=f"pv{pid}x{k}a", veth_b=f"pv{pid}x{k}b",
                     addr_a=f"{net}.1", addr_b=f"{net}.2")
    made: list[str] = []
    try:
        for ns in (pair.a, pair.b):
            _run(["ip", "netns", "add", ns])
            made.append(ns)
        # Created inside a, then one end moved to b: nothing ever sits in this host's
        # own namespace, so a crash here cannot leave a stray interface behind.
        _run(["ip", "-n", pair.a, "link", "add", pair.veth_a, "type", "veth", "peer",
              "name", pair.veth_b, "netns", pair.b])
        for ns, veth, addr in ((pair.a, pair.veth_a, pair.addr_a),
                               (pair.b, pair.veth_b, pair.addr_b)):
            _run(["ip", "-n", ns, "link", "set", "lo", "up"])
            _run(["ip", "-n", ns, "addr", "add", f"{addr}/24", "dev", veth])
            _run(["ip", "-n", ns, "link", "set", veth, "up"])
            _run(["ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", veth])
        yield pair
    finally:
        for ns in reversed(made):
            _run(["ip", "netns", "del", ns], check=False)


REFEREE_SIDE = "referee,opponent"  # the parts of the match in namespace a
PLAYERS_SIDE = "players"  # in namespace b


@dataclass
class SplitRun:
    """One match played as two ``psp-ros launch --nodes`` parts, one per namespace."""

    referee_dir: Path  # the referee side's run folder (summary.json)
    players_dir: Path  # the players side's (final_status_player_N.json)
    referee_code: int | None = None  # exit codes (None: stopped at the time-out)
    players_code: int | None = None
    summary: dict[str, Any] | None = None  # the referee's summary.json
    players_line: dict[str, Any] | None = None  # the players side's --json line
    dropped: int = 0  # datagrams the loss rules dropped during the match
    link: dict[str, int] = field(default_factory=dict)  # packets across b's veth end
    timed_out: str = ""  # what was still running when the bound ran out

    def logs(self, tail: int = 3000) -> str:
        """The end of both launchers' output and of the referee's log (for a failure)."""
        parts = []
        for path in (self.referee_dir.parent / "referee_side.out",
                     self.players_dir.parent / "players_side.out",
                     self.referee_dir / "referee.log"):
            with contextlib.suppress(OSError):
                parts.append(f"--- {path}\n{path.read_text(errors='replace')[-tail:]}")
        return "\n".join(parts)


def _stop_launcher(proc: subprocess.Popen[bytes], run_dir: Path) -> None:
    """SIGINT to a launcher's group (it stops its nodes), then SIGKILL to it and to every
    node its children.json names; bounded."""
    for sig, wait_s in ((signal.SIGINT, 20.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is None:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=wait_s)
    try:
        pids = json.loads((run_dir / "children.json").read_text())["children"].values()
    except (OSError, ValueError, KeyError):
        pids = []
    for pid in pids:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(int(pid), signal.SIGKILL)


def play_split(pair: NetnsPair, match_file: Path, run_root: Path, env: Mapping[str, str],
               timeout: float = 300.0, extra: Sequence[str] = ()) -> SplitRun:
    """Play ``match_file`` with the referee and opponent in ``pair.a`` and the players in
    ``pair.b`` (``psp-ros launch --nodes``, the same file, so the same seed), and wait
    for both launchers to end, at most ``timeout`` s; what is left is then stopped and
    named in ``timed_out``. ``env``: the processes' environment (``multihost_env`` is
    applied); ``extra``: more launch options for both sides."""
    env = multihost_env(env)
    run = SplitRun(run_root / "referee_side", run_root / "players_side")
    before = pair.dropped()
    procs: dict[str, tuple[subprocess.Popen[bytes], Path]] = {}
    try:
        for name, ns, parts, run_dir in (("players_side", pair.b, PLAYERS_SIDE,
                                          run.players_dir),
                                         ("referee_side", pair.a, REFEREE_SIDE,
                                          run.referee_dir)):
            argv = pair.exec_argv(ns, [sys.executable, "-m", "psp_ros.cli.main", "launch",
                                       str(match_file), "--nodes", parts, "--run-dir",
                                       str(run_dir), "--quiet", "--json", *extra])
            with (run_root / f"{name}.out").open("wb") as out:
                procs[name] = (subprocess.Popen(argv, env=env, stdin=subprocess.DEVNULL,
                                                stdout=out, stderr=subprocess.STDOUT,
                                                start_new_session=True), run_dir)
        deadline = time.monotonic() + timeout
        while any(p.poll() is None for p, _ in procs.values()) \
                and time.monotonic() < deadline:
            time.sleep(0.2)
        running = [name for name, (p, _) in procs.items() if p.poll() is None]
        if running:
            run.timed_out = (f"{' and '.join(running)} launcher still running after "
                             f"{timeout:.0f} s")
    finally:
        for proc, run_dir in procs.values():
            _stop_launcher(proc, run_dir)
    run.referee_code = None if run.timed_out else procs["referee_side"][0].returncode
    run.players_code = None if run.timed_out else procs["players_side"][0].returncode
    run.dropped = pair.dropped() - before
    run.link = pair.link_packets()
    with contextlib.suppress(OSError, ValueError):
        run.summary = json.loads((run.referee_dir / "summary.json").read_text())
    with contextlib.suppress(OSError, ValueError, IndexError):
        lines = (run_root / "players_side.out").read_text().strip().splitlines()
        run.players_line = json.loads(lines[-1])
    return run
