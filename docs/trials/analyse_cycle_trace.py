"""Per-cycle segments of a (c) run traced with cycle-trace.patch.

    git apply docs/trials/cycle-trace.patch      (in a scratch worktree, not on main)
    mkdir /tmp/tr && PSP_TRACE=/tmp/tr python docs/trials/measure_graph.py 5000 \\
        non-planning opp_a 11 /tmp/run       (run from that worktree: the nodes import
                                              psp_ros from the working directory)
    python docs/trials/analyse_cycle_trace.py /tmp/tr [--stalls]

Every process writes trace_<pid>.json at exit: (perf_counter_ns, tag, cycle) stamps;
perf_counter is CLOCK_MONOTONIC, so stamps of different processes compare. Prints the
median, p10 and p90 of each segment of the lockstep round trip (cycles 500 on), how
often the opponent's command is the last one in, how the cycle times spread, and with
--stalls which segments made each cycle over 5 ms.
"""
import collections
import glob
import json
import sys

import numpy as np

files = glob.glob(sys.argv[1] + "/trace_*.json")
ref = None
responders = []
for f in files:
    with open(f) as fh:
        ev = json.load(fh)
    tags = collections.Counter(e[1] for e in ev)
    if "ref_pub0" in tags:
        ref = ev
    elif tags.get("recv"):
        fixed, pending = [], None  # "recv" is stamped before the cycle is known
        for t, g, c in ev:
            if g == "recv":
                pending = t
                continue
            if g == "decoded" and pending is not None:
                fixed.append((pending, "recv", c))
                pending = None
            fixed.append((t, g, c))
        responders.append(fixed)


def first(ev, tag):
    d = {}
    for t, g, c in ev:
        if g == tag:
            d.setdefault(c, t)
    return d


def last(ev, tag):
    return {c: t for t, g, c in ev if g == tag}


def brain_time(ev):
    b, d = first(ev, "brains"), first(ev, "decoded")
    return np.median([b[c] - d[c] for c in b if c in d])


responders.sort(key=brain_time)  # the opponent (one brain) is quicker than 11 players
opp, pl = responders[0], responders[-1]
pub0, pub1 = first(ref, "ref_pub0"), first(ref, "ref_pub1")
team, cmd0, cmdl = first(ref, "ref_team"), first(ref, "ref_cmd"), last(ref, "ref_cmd")
s0 = first(ref, "ref_step0")
P = {k: first(pl, k) for k in ("recv", "decoded", "brains", "sent")}
Q = {k: first(opp, k) for k in ("recv", "decoded", "brains", "sent")}
cycles = sorted(c for c in pub0 if c in s0 and c in P["sent"] and c in Q["sent"]
                and c + 1 in pub0 and c > 500)
segments = {
    "cycle (publish to next publish)": lambda c: pub0[c + 1] - pub0[c],
    "referee: publish (encode, state, clock)": lambda c: pub1[c] - pub0[c],
    "players: published -> received": lambda c: P["recv"][c] - pub1[c],
    "players: decode": lambda c: P["decoded"][c] - P["recv"][c],
    "players: 11 brains": lambda c: P["brains"][c] - P["decoded"][c],
    "players: 11 sends": lambda c: P["sent"][c] - P["brains"][c],
    "players: last sent -> referee's last command": lambda c: cmdl[c] - P["sent"][c],
    "players: brains done -> referee's first command": lambda c: cmd0[c] - P["brains"][c],
    "opponent: published -> received": lambda c: Q["recv"][c] - pub1[c],
    "opponent: brain": lambda c: Q["brains"][c] - Q["decoded"][c],
    "opponent: send": lambda c: Q["sent"][c] - Q["brains"][c],
    "opponent: sent -> referee's callback": lambda c: team[c] - Q["sent"][c],
    "referee: last command -> step": lambda c: s0[c] - cmdl[c],
    "referee: step -> next publish": lambda c: pub0[c + 1] - s0[c],
}
for name, seg in segments.items():
    a = np.array([seg(c) for c in cycles]) / 1000
    print(f"{name:48s} median {np.median(a):7.1f} us  p10 {np.percentile(a, 10):7.1f}"
          f"  p90 {np.percentile(a, 90):7.1f}")
late = sum(team[c] > cmdl[c] for c in cycles)
print(f"the opponent's command is the last one in {late / len(cycles) * 100:.0f}% of cycles")
dt = np.array([pub0[c + 1] - pub0[c] for c in cycles]) / 1000
print(f"{len(dt)} cycles, mean {dt.mean():.0f} us, median {np.median(dt):.0f} us; share of "
      "the time in cycles of")
for lo, hi in ((0, 1000), (1000, 1500), (1500, 2000), (2000, 3000), (3000, 10000),
               (10000, np.inf)):
    m = (dt >= lo) & (dt < hi)
    print(f"   {lo:>6}-{hi:<6} us: {m.sum():5d} cycles, {dt[m].sum() / dt.sum() * 100:5.1f}%")
if "--stalls" in sys.argv:
    for c in cycles:
        if pub0[c + 1] - pub0[c] > 5e6:
            parts = {k: seg(c) for k, seg in list(segments.items())[1:]}
            print(c, f"{(pub0[c + 1] - pub0[c]) / 1e6:.1f} ms:",
                  "; ".join(f"{k} {v / 1e6:.2f} ms" for k, v in parts.items() if v > 5e5))
