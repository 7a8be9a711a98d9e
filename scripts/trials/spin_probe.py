"""The VM's stalls: how long a busy loop on an idle machine is held up (docs/performance.md).

    python spin_probe.py [SECONDS]

The loop reads the clock without ever waiting; every gap over 2 ms between two reads is
time the loop did not get. Prints each gap's start (ms from the start) and length, then
the total. On the 2-core VM of these docs: gaps of 10-42 ms every ~500 ms, idle machine.
That is the period of this VM's kdamond (DAMON) sampling (sample_us = 500000 under
/sys/kernel/mm/damon/admin/kdamonds/0/contexts/0/monitoring_attrs/intervals), but
kdamond was not switched off to check: it is the machine's, not ours.
"""
import sys
import time

seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 5.0
t0 = last = time.perf_counter()
gaps = []
while last - t0 < seconds:
    now = time.perf_counter()
    if now - last > 0.002:
        gaps.append((last - t0, now - last))
    last = now
for start, gap in gaps:
    print(f"at {start * 1e3:8.1f} ms: {gap * 1e3:5.1f} ms")
lost = sum(g for _, g in gaps)
print(f"{len(gaps)} gaps over 2 ms in {seconds:.0f} s, {lost * 1e3:.0f} ms in all "
      f"({lost / seconds * 100:.1f}%)")
