"""``psp-ros bench env``: steps per second of the PettingZoo environment, beside the match.

Every figure is one core, sampled actions (each agent's ``action_space.sample()``, as
PettingZoo's ``performance_benchmark`` and a random policy do), measured in this run:

- the headless match (non-planning vs opp_a, both brains; ``psp-ros bench headless``'s
  full match), cycles/s: the reference;
- ``SoccerParallelEnv`` in the Parallel API, one line per action form (dict, discrete,
  box): env steps (cycles) per second, 11 agents against opp_a;
- the same env in the AEC API (``parallel_to_aec``; 11 agent steps, each with
  ``last()``, per cycle), in the form of ``--action-type``;
- a SuperSuit vector env, CleanRL's recipe (``pettingzoo_env_to_vec_env_v1`` then
  ``concat_vec_envs_v1(..., num_cpus=0, base_class="gymnasium")``), cycles per second
  summed over its ``--copies``, when supersuit (the ``rl`` extra) is installed and the
  form is not dict (a vector env cannot batch Dict actions).

Each env figure is also given as a ratio to the match's. The rates are per second of
this process's CPU time (``time.process_time``; all of it is one thread): on an idle
machine that is wall time, on a shared one it leaves out the time other processes took
the core. ``--repeat N`` interleaves N rounds (match, envs, match, envs, ...) and gives
each figure's median, and each ratio as the median of the rounds' own ratios. The last
line printed is one JSON object.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import statistics
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from psp_ros.args import seed

if TYPE_CHECKING:
    from psp_ros.envs import SoccerParallelEnv
    from psp_ros.sim.config import SimConfig

# psp_ros.envs.soccer.ACTION_TYPES (the env and the match are imported when the bench
# runs: `psp-ros --help` does not wait a second for the world's modules)
ACTION_TYPES = ("dict", "discrete", "box")
Runner = Callable[[int], int]  # plays about n cycles, returns how many it played


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``psp-ros bench env`` (registered by psp_ros.cli.bench)."""
    p.add_argument("--cycles", type=int, default=3000,
                   help="cycles per measurement (default 3000, one episode of the env)")
    p.add_argument("--repeat", type=int, default=3,
                   help="interleaved rounds; the figures are the medians (default 3)")
    p.add_argument("--action-type", choices=ACTION_TYPES, default="discrete",
                   help="action form of the AEC and SuperSuit measurements (default "
                        "discrete, CleanRL's); the Parallel API is measured in all three")
    p.add_argument("--copies", type=int, default=2,
                   help="env copies in the SuperSuit vector env (default 2)")
    p.add_argument("--seed", type=seed, default=1, help="seed of every measurement")
    p.set_defaults(func=run)


def match_runner(cfg: SimConfig, seed_: int) -> Runner:
    """The headless match of ``psp-ros bench headless``."""
    from psp_ros.experiments.match import Match

    match = Match("non-planning", "opp_a", cfg, seed_)

    def play(n: int) -> int:
        match.run(n)
        return n

    return play


def _seeded_env(cfg: SimConfig, form: str, seed_: int) -> SoccerParallelEnv:
    from psp_ros.envs import SoccerParallelEnv

    env = SoccerParallelEnv(config=cfg, action_type=form)
    for k, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(seed_ + k)
    env.reset(seed=seed_)
    return env


def parallel_runner(cfg: SimConfig, form: str, seed_: int) -> Runner:
    """The Parallel API with sampled actions; a new episode when one ends."""
    env = _seeded_env(cfg, form, seed_)

    def play(n: int) -> int:
        for _ in range(n):
            if not env.agents:
                env.reset()
            env.step({a: env.action_space(a).sample() for a in env.agents})
        return n

    return play


def aec_runner(cfg: SimConfig, form: str, seed_: int) -> Runner:
    """The AEC API (``parallel_to_aec``): per cycle, every agent's ``last()`` and step."""
    from pettingzoo.utils.conversions import parallel_to_aec

    env = parallel_to_aec(_seeded_env(cfg, form, seed_))
    env.reset(seed=seed_)

    def play(n: int) -> int:
        for _ in range(n):
            if not env.agents or all(env.truncations.values()):
                env.reset()
            for _ in range(env.num_agents):
                agent = env.agent_selection
                env.last()
                env.step(env.action_space(agent).sample())
        return n

    return play


def supersuit_runner(cfg: SimConfig, form: str, seed_: int, copies: int) -> Runner:
    """CleanRL's SuperSuit vector env; a batch of sampled actions per vector step."""
    import supersuit as ss  # the optional extra rl: only when installed (run() checks)

    from psp_ros.envs import SoccerParallelEnv

    env = SoccerParallelEnv(config=cfg, action_type=form)
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), copies, num_cpus=0,
                                base_class="gymnasium")
    vec.reset(seed=seed_)
    space = vec.action_space  # one agent's: the vector env batches them
    space.seed(seed_)

    def play(n: int) -> int:
        steps = max(1, n // copies)
        for _ in range(steps):
            vec.step(np.stack([space.sample() for _ in range(vec.num_envs)]))
        return steps * copies

    return play


def _rate(play: Runner, cycles: int) -> float:
    start = time.process_time()
    done = play(cycles)
    return done / (time.process_time() - start)


def run(args: argparse.Namespace) -> int:
    if args.cycles < 100:
        raise ValueError("--cycles must be >= 100")
    if args.repeat < 1:
        raise ValueError("--repeat must be >= 1")
    if args.copies < 1:
        raise ValueError("--copies must be >= 1")
    from psp_ros.sim.config import load_sim_config

    cfg = load_sim_config()
    form = args.action_type
    runners: dict[str, Runner] = {"match": match_runner(cfg, args.seed)}
    labels = {"match": "headless match (non-planning vs opp_a)"}
    for f in ACTION_TYPES:
        runners[f"parallel_{f}"] = parallel_runner(cfg, f, args.seed)
        labels[f"parallel_{f}"] = f"Parallel API, {f} actions"
    runners["aec"] = aec_runner(cfg, form, args.seed)
    labels["aec"] = f"AEC API (parallel_to_aec), {form} actions"
    skipped = None
    if importlib.util.find_spec("supersuit") is None:
        skipped = "supersuit is not installed (pip install '.[rl]')"
    elif form == "dict":
        skipped = "a vector env cannot batch dict actions (--action-type discrete or box)"
    else:
        runners["supersuit"] = supersuit_runner(cfg, form, args.seed, args.copies)
        labels["supersuit"] = f"SuperSuit vector env, {args.copies} copies, {form} actions"
    for play in runners.values():  # first calls (numba kernels, first paths) untimed
        play(100)
    rates: dict[str, list[float]] = {k: [] for k in runners}
    for round_ in range(args.repeat):
        for key, play in runners.items():
            rates[key].append(_rate(play, args.cycles))
        if args.repeat > 1:
            print(f"round {round_ + 1}/{args.repeat}: " + ", ".join(
                f"{k} {v[-1]:,.0f}" for k, v in rates.items()), flush=True)
    median = {k: statistics.median(v) for k, v in rates.items()}
    ratio = {k: statistics.median(r / m for r, m in zip(v, rates["match"], strict=True))
             for k, v in rates.items() if k != "match"}
    width = max(len(label) for label in labels.values())
    print(f"{labels['match']:{width}s}  {median['match']:8,.0f} cycles/s")
    for key in ratio:
        print(f"{labels[key]:{width}s}  {median[key]:8,.0f} steps/s  "
              f"{ratio[key]:.2f} of the match")
    if skipped:
        print(f"SuperSuit vector env: skipped, {skipped}")
    result: dict[str, Any] = {
        "bench": "env", "cycles": args.cycles, "repeat": args.repeat, "action_type": form,
        "copies": args.copies, "match_cycles_per_s": round(median["match"]),
        **{f"{k}_steps_per_s": round(v) for k, v in median.items() if k != "match"},
        **{f"{k}_over_match": round(v, 3) for k, v in ratio.items()},
        "supersuit_skipped": skipped,
    }
    print(json.dumps(result))
    return 0
