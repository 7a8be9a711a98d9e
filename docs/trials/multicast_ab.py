"""Unicast vs multicast world state, interleaved rounds of one graph.

python multicast_ab.py CYCLES HOME PLAYERS_PER_PROCESS ROUNDS [AWAY]
(multicast: FASTDDS_DEFAULT_PROFILES_FILE=multicast-profiles.xml, beside this script)
"""
import os
import statistics
import sys
from pathlib import Path

from psp_ros.cli.bench_distributed import measure

cyc, home, ppp, rounds = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
away = sys.argv[5] if len(sys.argv) > 5 else "opp_a"
profiles = str(Path(__file__).resolve().with_name("multicast-profiles.xml"))
rates = {"unicast": [], "multicast": []}
for r in range(rounds):
    for mode in rates:
        if mode == "multicast":
            os.environ["FASTDDS_DEFAULT_PROFILES_FILE"] = profiles
        else:
            os.environ.pop("FASTDDS_DEFAULT_PROFILES_FILE", None)
        s = measure(f"{mode}{r}", Path("/tmp/multicast_ab"), seed=1, max_cycles=cyc,
                    lockstep_timeout=5.0, home=home, away=away, players_per_process=ppp)
        rates[mode].append(s["cycles_per_second"])
        print(mode, s["cycles_per_second"], flush=True)
print(home, away, ppp, {m: (statistics.median(v), sorted(v)) for m, v in rates.items()})
