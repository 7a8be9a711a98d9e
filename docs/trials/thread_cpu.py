"""Each thread's CPU and context switches over a while (session 13), from /proc.

    python thread_cpu.py PID SECONDS

Run it beside a long match on one node's process id (``pgrep -f referee_node``).
CPU is in clock ticks a second (100 a second is one core).
"""
import os
import sys
import time
from pathlib import Path


def snap(pid: int) -> dict[str, tuple[str, int, int, int]]:
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            base = Path(f"/proc/{pid}/task/{tid}")
            name = (base / "comm").read_text().strip()
            status = dict(line.split(":\t", 1)
                          for line in (base / "status").read_text().splitlines()
                          if ":\t" in line)
            fields = (base / "stat").read_text().rsplit(")", 1)[1].split()
            out[tid] = (name, int(status["voluntary_ctxt_switches"]),
                        int(status["nonvoluntary_ctxt_switches"]),
                        int(fields[11]) + int(fields[12]))
        except (FileNotFoundError, ProcessLookupError):
            pass
    return out


pid, seconds = int(sys.argv[1]), float(sys.argv[2])
a = snap(pid)
time.sleep(seconds)
b = snap(pid)
rows = [(tid, *b[tid]) for tid in b if tid in a]
rows.sort(key=lambda r: a[r[0]][3] - r[4])
for tid, name, vol, inv, cpu in rows:
    _, vol0, inv0, cpu0 = a[tid]
    if cpu > cpu0 or vol > vol0:
        print(f"{tid:>7} {name:16s} cpu {(cpu - cpu0) / seconds:5.1f} ticks/s, switches "
              f"{(vol - vol0) / seconds:6.0f}/s voluntary, {(inv - inv0) / seconds:5.0f}/s "
              f"involuntary")
