"""Every thread's CPU a lockstep cycle in a running graph, by process role (docs/performance.md).

    python graph_threads.py HOME AWAY PPP CYCLES

Launches the graph (PPP players per process), waits 25 s for it to run, then reads
every thread's run time (/proc/PID/task/TID/schedstat) of the referee, player and
opponent processes 10 s apart and divides by the cycles of those 10 s (the match's
own rate, from its summary): CYCLES must keep the match running past 35 s.
Also prints, a cycle: each role's minor page faults and context switches (voluntary,
involuntary; /proc/PID/stat and status), and the machine's UDP datagrams sent
(/proc/net/snmp: every process of the machine counts). ROS_DOMAIN_ID: the environment's,
else 213; the transport as the environment says (the bench's UDPv4 unless
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST). The logs go to a new temporary folder.
"""
import collections
import json
import os
import re
import subprocess
import sys
import tempfile
import time

home, away, ppp, cycles = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
env = dict(os.environ)
env.setdefault("ROS_DOMAIN_ID", "213")
run = tempfile.mkdtemp(prefix=f"graph_threads_{home}_{ppp}_")
p = subprocess.Popen([sys.executable, "-m", "psp_ros.cli.main", "launch",
                      "--home", home, "--away", away, "--players-per-process", ppp,
                      "--max-cycles", cycles, "--quiet", "--run-dir", run],
                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, text=True)
def children(pid):
    out = subprocess.run(["ps", "-o", "pid=,args=", "--ppid", str(pid)],
                         capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        cpid, args = line.strip().split(" ", 1)
        role = "referee" if "referee" in args else "opponent" if "opponent" in args else "players"
        res[int(cpid)] = role
    return res
def udp_sent():
    with open("/proc/net/snmp") as f:
        rows = [line.split() for line in f if line.startswith("Udp:")]
    return int(rows[1][rows[0].index("OutDatagrams")])
def sample(kids):
    acc, events = collections.Counter(), collections.Counter()
    for pid, role in kids.items():
        try:
            with open(f"/proc/{pid}/stat") as f:
                events[(role, "minor faults")] += int(f.read().rsplit(")", 1)[1].split()[7])
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/comm") as f:
                    name = f.read().strip()
                name = re.sub(r"[.\d]+$", "", name) if name.startswith("dds") else name
                with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
                    ns = int(f.read().split()[0])
                acc[(role, name)] += ns
                with open(f"/proc/{pid}/task/{tid}/status") as f:
                    for line in f:
                        key = line.split(":")[0]
                        if key in ("voluntary_ctxt_switches", "nonvoluntary_ctxt_switches"):
                            events[(role, key.split("_")[0] + " switches")] += int(line.split()[1])
        except FileNotFoundError:
            pass
    events[("machine", "UDP datagrams sent")] = udp_sent()
    return acc, events
time.sleep(25)
kids = children(p.pid)
(s0, e0) = sample(kids)
t0 = time.monotonic()
time.sleep(10)
(s1, e1) = sample(kids)
t1 = time.monotonic()
out = p.communicate()[0]
summary = json.loads(out.strip().splitlines()[-1])
rate = summary["cycles_per_second"]
n = rate * (t1 - t0)
print(f"{home} v {away}, {ppp} per process: {rate} cycles/s; CPU µs a cycle:")
tot = 0
per_role = collections.Counter()
for k in sorted(s1, key=lambda k: -(s1[k] - s0.get(k, 0))):
    d = (s1[k] - s0.get(k, 0)) / n / 1e3
    tot += d
    per_role[k[0]] += d
    if d > 1:
        print(f"  {k[0]:9s} {k[1]:16s} {d:8.1f}")
print(f"  total {tot:.0f} µs a cycle; wall {1e6/rate:.0f} µs; cores busy {tot*rate/1e6:.2f}")
print("  by role:", {r: round(v) for r, v in per_role.items()})
print("  a cycle:", ", ".join(f"{r} {what} {(e1[(r, what)] - e0[(r, what)]) / n:.2f}"
                            for r, what in sorted(e1)))
