"""load_kernels prepares every kernel of a step with the argument types a match uses."""

import json
import subprocess
import sys

# Run in a fresh interpreter: in this one, earlier tests have called the kernels already.
_PROBE = """
import json
from psp_ros.experiments.match import Match
from psp_ros.sim import kernels
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import load_kernels

def signatures():
    return {name: [str(s) for s in getattr(kernels, name).signatures]
            for name in ("sanitise", "turn_and_dash", "kick", "before_motion", "after_motion")}

before = signatures()
cfg = load_sim_config()
load_kernels(cfg)
loaded = signatures()
match = Match("non-planning", "opp_a", cfg, 3)
modes = set()
match.run(400, on_cycle=lambda state: modes.add(state.play_mode.name))
print(json.dumps({"before": before, "loaded": loaded, "after": signatures(),
                  "modes": sorted(modes)}))
"""


def test_a_match_after_load_kernels_needs_no_new_specialisation():
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         check=True, timeout=120)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert all(not sigs for sigs in got["before"].values())  # numba loads lazily
    assert all(len(sigs) == 1 for sigs in got["loaded"].values()), got["loaded"]
    assert "PLAY_ON" in got["modes"]  # the kick-off was kicked: the match reached kick
    assert got["after"] == got["loaded"]

