"""A change's effect on the distributed rate: two checkouts, interleaved (docs/performance.md).

    python ab_trees.py BASE NEW CYCLES HOME PPP ROUNDS RUN_DIR

BASE and NEW are working trees (e.g. `git worktree add /tmp/base <commit>`, each with
the project's .venv linked in). Each measurement runs measure_graph.py with the tree
as working directory: the node processes import psp_ros from there (`python -m` puts
the working directory first), not from the editable install. Rounds alternate which
tree goes first; prints every rate, the medians and the pairs' NEW/BASE ratios.
"""
import statistics
import subprocess
import sys
from pathlib import Path

base, new = Path(sys.argv[1]), Path(sys.argv[2])
cycles, home, ppp, rounds = sys.argv[3], sys.argv[4], sys.argv[5], int(sys.argv[6])
run_dir = Path(sys.argv[7])
rates: dict[str, list[float]] = {"base": [], "new": []}
for r in range(rounds):
    order = (("new", new), ("base", base)) if r % 2 == 0 else (("base", base), ("new", new))
    for name, tree in order:
        out = subprocess.run(
            [str(tree / ".venv/bin/python"), "scripts/trials/measure_graph.py", cycles, home,
             "opp_a", ppp, str(run_dir / name)],
            cwd=tree, capture_output=True, text=True, check=True).stdout
        rates[name].append(float(out.split()[-1]))
        print(name, rates[name][-1], flush=True)
ratios = [n / b for n, b in zip(rates["new"], rates["base"], strict=True)]
print({k: sorted(v) for k, v in rates.items()})
print(f"medians: base {statistics.median(rates['base']):.1f}, new "
      f"{statistics.median(rates['new']):.1f}; new/base per pair "
      f"{[round(x, 2) for x in ratios]}, median {statistics.median(ratios):.3f}")
