"""Throughput of PSPLearner.decide + reward: ``python -m psp_ros.learning.bench``.

The last line printed is JSON, for scripts.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from psp_ros.learning.agent import PSPLearner
from psp_ros.learning.config import LearnerConfig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--decisions", type=int, default=200_000)
    parser.add_argument("--plans", type=int, default=5, help="active plans per decision")
    args = parser.parse_args(argv)

    config = LearnerConfig()
    rng = np.random.default_rng(0)
    # A pool of feature sets reused cyclically, so generating them is not timed.
    feature_sets = [rng.uniform(-1.0, 1.0, (args.plans, config.n_features)) for _ in range(1024)]
    rewards = (rng.random(1024) < 0.1).astype(float).tolist()
    learner = PSPLearner(config, seed=1)

    start = time.perf_counter()
    for i in range(args.decisions):
        learner.decide(feature_sets[i & 1023])
        learner.reward(rewards[i & 1023])
    elapsed = time.perf_counter() - start

    rate = args.decisions / elapsed
    print(f"{args.decisions} decisions of {args.plans} active plans in {elapsed:.3f} s")
    print(f"{rate:,.0f} decisions/s ({1e6 / rate:.2f} us per decide + reward)")
    print(
        json.dumps(
            {
                "decisions": args.decisions,
                "plans": args.plans,
                "seconds": elapsed,
                "decisions_per_s": rate,
                "theta": learner.theta.tolist(),
            }
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
