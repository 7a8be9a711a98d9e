"""The world-state publish time of a trace made with lockstep-trace.patch:
python publish_time.py DIR."""
import glob
import json
import sys

import numpy as np

for f in glob.glob(sys.argv[1] + "/trace_*.json"):
    with open(f) as fh:
        d = json.load(fh)
    ev = d['ev']
    tags = {e[1] for e in ev}
    if "ref_pub0" in tags:
        p0 = {}
        p1 = {}
        for t, tag, c in ev:
            if tag == "ref_pub0":
                p0[c] = t
            if tag == "ref_pub1":
                p1[c] = t
        dur = np.array([p1[c] - p0[c] for c in p0 if c in p1 and 500 < c < 2500]) / 1000
        cyc = np.diff(np.array([p0[c] for c in sorted(p0) if 500 < c < 2500])) / 1000
        print("world-state publish us: median", np.median(dur), "mean", dur.mean(),
              " cycle median", np.median(cyc))
