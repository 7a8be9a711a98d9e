"""Per-cycle medians of a (c) trace made with lockstep-trace.patch: python analyse_trace.py DIR."""
import collections
import glob
import json
import sys

import numpy as np

files = glob.glob(sys.argv[1] + "/trace_*.json")
procs = {}
cpu = {}
for f in files:
    with open(f) as fh:
        d = json.load(fh)
    ev = d['ev']
    cpu[f] = d
    tags = collections.Counter(e[1] for e in ev)
    kind = "ref" if "ref_pub0" in tags else ("players" if tags["pub"] > 20000 else "opp")
    procs[kind] = ev
    cyc = max(e[2] for e in ev if e[1] in ('brain0','ref_pub0'))
    (c0,u0,s0),(c1,u1,s1) = d['cpu']
    print(kind, 'steady cpu us/cycle', round(((u1+s1)-(u0+s0))/(c1-c0)*1e6,1),
          'user', round((u1-u0)/(c1-c0)*1e6,1), 'threads', d['threads'])
ref = procs["ref"]
pl = procs["players"]
op = procs["opp"]
# referee per cycle: pub0 time for cycle c
pub0 = {}
step0 = {}
step1 = {}
cmds = collections.defaultdict(list)
cur = None
for t, tag, c in ref:
    if tag == "ref_pub0":
        pub0[c] = t
        cur = c
    elif tag == "ref_step0":
        step0[c] = t
    elif tag == "ref_step1":
        step1[c-1] = t
    elif tag in ("ref_cmd", "ref_team"):
        cmds[cur].append((t, tag, c))
# players: recv times (cycle follows from subsequent brain0)
precv = {}
pfirst = {}
plast = {}
brains = collections.defaultdict(float)
last_recv = None
for t, tag, c in pl:
    if tag == "recv":
        last_recv = t
    elif tag == "brain0":
        if c not in precv:
            precv[c] = last_recv
        b0 = t
    elif tag == "brain1":
        brains[c] += t - b0
    elif tag == "pub":
        pfirst.setdefault(c, t)
        plast[c] = t
orecv = {}
opub = {}
last = None
for t, tag, c in op:
    if tag == "recv":
        last = t
    elif tag == "brain0":
        orecv.setdefault(c, last)
    elif tag == "pub":
        opub[c] = t
rows = []
for c in range(500, 2500):
    if c not in pub0 or c not in precv or c not in step0 or c+1 not in pub0:
        continue
    cm = cmds[c]
    last_cmd = max(t for t, _, _ in cm)
    rows.append([
        precv[c] - pub0[c],            # ref publish -> players receive
        plast[c] - precv[c],           # players: receive -> last publish
        brains[c],                     # of which brains
        last_cmd - plast[c],           # last player publish -> ref last cmd callback
        orecv[c] - pub0[c], opub[c] - orecv[c],  # opp latency, opp work
        step0[c] - last_cmd,           # last callback -> step start
        step1[c] - step0[c],           # step
        pub0[c+1] - step1[c],          # step end -> next publish
        pub0[c+1] - pub0[c],           # cycle
    ])
a = np.array(rows) / 1000.0
names = ["pub->players recv", "players recv->last pub", "  brains", "last pub->ref last cmd",
         "pub->opp recv", "opp work", "last cmd->step", "step", "step->next pub", "CYCLE"]
for n, col in zip(names, a.T, strict=False):
    print(f"{n:26s} median {np.median(col):8.1f} us   mean {col.mean():8.1f}")
