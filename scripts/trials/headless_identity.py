"""Five headless matches as digests, equal before and after a speed change (docs/performance.md).

    python headless_identity.py > digests.txt      (in each checkout, then diff)

Each line: the score, the goals, a SHA-256 of the final world and, for a learning team,
its learner digest and theta in float.hex.
"""
import hashlib

import numpy as np

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.teams import build_team

cfg = load_sim_config()
def world_hash(s):
    h = hashlib.sha256()
    for a in (s.ball_pos, s.ball_vel, s.pos, s.vel, s.heading):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]
for home, away, pool, cyc in [("psp","opp_a","plans/pool30",9000),
                             ("psp","opp_b","plans/pool45",6000),
                             ("random-plans","opp_a","plans/pool30",6000),
                             ("non-planning","opp_b",None,6000),("opp_a","opp_b",None,4000)]:
    if pool:
        from psp_ros.config import config_dir
        def spec(rng, h=home, p=pool):
            return build_team(h, cfg, rng, pool=str(config_dir()/p))
    else:
        spec = home
    m = Match(spec, away, cfg, 5)
    m.run(cyc)
    r = m.result()
    extra = ""
    if hasattr(m.home, "chooser"):
        extra = (m.home.chooser.state_digest()[:16] + " "
                 + ",".join(float(w).hex() for w in m.home.chooser.theta))
    print(home, away, r.score, len(r.goal_cycles), world_hash(m.state), extra, flush=True)
