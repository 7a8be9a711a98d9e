"""What is the plan choice worth against an opponent? Counterfactual branching.

A learner can only gain by choosing among the active plans if the choice changes what
happens next, and only as much as its features let a Boltzmann policy tell the better
plans from the worse. This measures both, without learning anything:

1. Play a match of planning without learning (``random-plans``) against the opponent
   and note every decision that had more than one active plan.
2. Replay the same match (it is deterministic). Just before each such decision, copy
   the whole match once per active plan, force that plan in its copy, and count our
   goals in the next ``horizon`` cycles. After the forced choice every copy goes on
   with the same random stream (common random numbers), so the copies differ only by
   the plan chosen.

From the samples (one per decision: the active plans' features and the goals after
each) :func:`summarise` gives the value of the uniform choice, each plan's advantage
over it, and the best *fixed* theta on a grid: chosen on half of the decisions and
scored on the other half (two-fold cross-validation), so noise that favours one theta
on these samples does not count as a gain.

What this measures is the worth of *one* decision, with every later one uniform, over
``horizon`` cycles. It is not a bound on what a policy gains: a policy changes every
decision, and with them where the play goes and which plans are active at the next
decision, which one branched decision does not show. Against the opp_b that holds a
line, the held-out gain here was within noise of zero while a fixed wing-leaning theta
scored about two fifths more than the uniform choice over whole matches
(docs/experiments.md, "What a fixed theta scores"). A large gain here means the choice
matters; a small one does not mean it does not: compare fixed thetas over whole matches
before concluding that.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from psp_ros.experiments.match import Match
from psp_ros.experiments.stats import mean_ci
from psp_ros.plans import features_of
from psp_ros.sim.config import SimConfig
from psp_ros.teams import build_team
from psp_ros.teams.planning import PlanningTeam, RandomChooser

#: Theta grid for the best fixed theta (per weight; 3 weights -> 125 points).
THETA_GRID = (-16.0, -8.0, 0.0, 8.0, 16.0)

#: Decisions a plan must have been active at for its advantage to be listed or plotted.
MIN_PLAN_SAMPLES = 5


class ForcingChooser:
    """The random chooser, with one choice that can be forced.

    It always draws its own choice first, so the stream of every later decision is the
    same whether or not one was forced. ``log`` gets the number of active plans of each
    decision, for finding the decisions that had a choice.
    """

    def __init__(self, inner: RandomChooser) -> None:
        self.inner = inner
        self.force: int | None = None
        self.log: list[int] = []

    def decide(self, features: np.ndarray) -> int:
        k = self.inner.decide(features)
        self.log.append(len(features))
        if self.force is not None:
            if not 0 <= self.force < len(features):
                raise RuntimeError(f"forced choice {self.force} of {len(features)} plans")
            k, self.force = self.force, None
        return k

    def reward(self, r: float) -> None:
        self.inner.reward(r)

    def end_episode(self) -> None:
        self.inner.end_episode()

    @property
    def decisions(self) -> int:
        return self.inner.decisions

    @property
    def theta(self) -> np.ndarray:
        return self.inner.theta

    def state_digest(self) -> str:
        return self.inner.state_digest()


@dataclass(frozen=True, slots=True)
class DecisionSample:
    """One decision with a choice: the active plans, their features, the goals after each."""

    seed: int
    cycle: int
    plans: tuple[str, ...]
    features: np.ndarray  # (n, 3)
    goals: np.ndarray  # (n,) our goals in the horizon after choosing each plan


def _match(opponent: str, pool: str | Path | None, config: SimConfig, seed: int) -> Match:
    def home(rng: np.random.Generator) -> PlanningTeam:
        team = build_team("random-plans", config, rng, pool=pool)
        assert isinstance(team, PlanningTeam) and isinstance(team.chooser, RandomChooser)
        team.chooser = ForcingChooser(team.chooser)
        return team

    return Match(home, opponent, config, seed)


def choice_cycles(opponent: str, pool: str | Path | None, config: SimConfig, seed: int,
                  decisions: int, warmup_cycles: int = 0,
                  max_cycles: int | None = None) -> list[int]:
    """Cycles (of the state the decision was taken in) of the first ``decisions``
    decisions with more than one active plan at or after ``warmup_cycles``; fewer only
    if the match ends or ``max_cycles`` (default: 100 simulated hours more) pass first."""
    if decisions < 1:
        raise ValueError("decisions must be >= 1")
    limit = warmup_cycles + 3_600_000 if max_cycles is None else max_cycles
    m = _match(opponent, pool, config, seed)
    chooser = m.home.chooser
    found: list[int] = []
    while len(found) < decisions and m.state.cycle < limit and not m.referee.finished:
        cycle, before = m.state.cycle, len(chooser.log)
        m.step()
        if len(chooser.log) > before and chooser.log[-1] > 1 and cycle >= warmup_cycles:
            found.append(cycle)
    return found


def branch_values(opponent: str, pool: str | Path | None, config: SimConfig, seed: int,
                  cycles: Sequence[int], horizon: int) -> list[DecisionSample]:
    """Replay the match of ``seed`` and branch at each of ``cycles`` (from
    :func:`choice_cycles`, ascending): one sample per decision (module doc)."""
    if horizon < 1:
        raise ValueError("horizon must be >= 1")
    m = _match(opponent, pool, config, seed)
    samples: list[DecisionSample] = []
    for cycle in cycles:
        while m.state.cycle < cycle:
            m.step()
        team = m.home
        active = team.executor.active(m.state)
        feats = np.array([features_of(team.compiled[i], m.state, b) for i, b in active])
        goals = np.zeros(len(active))
        for k in range(len(active)):
            branch = copy.deepcopy(m)
            branch.home.chooser.force = k
            before = branch.referee.score[0]
            branch.step()
            run = branch.home.run
            if run is None or run.index != active[k][0]:
                raise RuntimeError(f"seed {seed}, cycle {cycle}: the forced plan "
                                   f"{team.compiled[active[k][0]].name} did not start")
            for _ in range(horizon - 1):
                branch.step()
            goals[k] = branch.referee.score[0] - before
        samples.append(DecisionSample(seed, cycle, tuple(team.compiled[i].name
                                                         for i, _ in active), feats, goals))
    return samples


# --- analysis ---------------------------------------------------------------------------
def boltzmann(features: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """The policy's probabilities over the active plans (temperature 1)."""
    u = features @ theta
    p = np.exp(u - u.max())
    return p / p.sum()


def _policy_gain(samples: Sequence[DecisionSample], theta: np.ndarray) -> np.ndarray:
    """Per sample: expected goals under theta minus under the uniform choice."""
    return np.array([boltzmann(s.features, theta) @ s.goals - s.goals.mean() for s in samples])


def _best_theta(samples: Sequence[DecisionSample], grid: Sequence[np.ndarray]) -> np.ndarray:
    gains = [float(_policy_gain(samples, th).mean()) for th in grid]
    return grid[int(np.argmax(gains))]


def _advantages(samples: Sequence[DecisionSample]) -> dict[str, list[float]]:
    adv: dict[str, list[float]] = {}
    for s in samples:
        for name, g in zip(s.plans, s.goals, strict=True):
            adv.setdefault(name, []).append(float(g - s.goals.mean()))
    return adv


def _preference_gain(train: Sequence[DecisionSample], test: Sequence[DecisionSample]
                     ) -> np.ndarray:
    """Per test sample: goals of the active plan with the best mean advantage on
    ``train`` (unseen plans count 0; ties go to the first listed), minus the uniform."""
    adv = {k: float(np.mean(v)) for k, v in _advantages(train).items()}
    out = []
    for s in test:
        k = int(np.argmax([adv.get(name, 0.0) for name in s.plans]))
        out.append(s.goals[k] - s.goals.mean())
    return np.array(out)


def summarise(samples: Sequence[DecisionSample],
              grid_values: Sequence[float] = THETA_GRID) -> dict[str, Any]:
    """Value of the uniform choice, plan advantages, and the best fixed theta (held out).

    ``uniform``: mean goals in the horizon after a uniform choice. ``plans``: per plan,
    its mean advantage (its goals minus the mean over the plans active with it) and a
    95 % interval. ``best_theta``: the grid point that gains most on all samples, and
    ``held_out_gain``: the gain of the theta chosen on the other half, per sample (its
    mean and interval, also relative to ``uniform``). ``plan_preference_held_out_gain``:
    the same for always choosing the plan with the best advantage on the other half,
    whatever its features (per decision, as everything here: module doc).
    """
    if len(samples) < 2:
        raise ValueError("need at least 2 decision samples")
    uniform = np.array([s.goals.mean() for s in samples])
    grid = [np.array(t) for t in itertools.product(grid_values, repeat=3)]
    halves = (samples[0::2], samples[1::2])
    held = np.concatenate([_policy_gain(halves[1 - h], _best_theta(halves[h], grid))
                           for h in (0, 1)])
    best = _best_theta(samples, grid)
    best_gain = _policy_gain(samples, best)
    preference = np.concatenate([_preference_gain(halves[h], halves[1 - h]) for h in (0, 1)])
    adv = _advantages(samples)
    base = float(uniform.mean())

    def interval(values: np.ndarray, relative: bool = False) -> dict[str, float]:
        m, half = mean_ci(values[:, None])
        out = {"mean": float(m[0]), "ci95": float(half[0])}
        if relative and base > 0:
            out["relative"] = float(m[0]) / base
        return out

    plans = {name: {"n": len(v), **interval(np.array(v))} for name, v in adv.items()}
    return {
        "decisions": len(samples),
        "mean_active": float(np.mean([len(s.plans) for s in samples])),
        "uniform": interval(uniform),
        "best_theta": [float(w) for w in best],
        "best_theta_gain_in_sample": interval(best_gain, relative=True),
        "held_out_gain": interval(held, relative=True),
        "plan_preference_held_out_gain": interval(preference, relative=True),
        "plans": dict(sorted(plans.items(), key=lambda kv: -kv[1]["mean"])),
    }


def sample_rows(samples: Sequence[DecisionSample]) -> list[dict[str, Any]]:
    """One CSV row per (decision, active plan)."""
    rows = []
    for d, s in enumerate(samples):
        for name, f, g in zip(s.plans, s.features, s.goals, strict=True):
            rows.append({"seed": s.seed, "decision": d, "cycle": s.cycle, "plan": name,
                         "f_left": f[0], "f_right": f[1], "f_goal": f[2], "goals": g})
    return rows


def format_summary(summary: dict[str, Any], horizon: int, top: int = 8) -> str:
    """The summary as a few lines for the terminal."""
    u, h, b = summary["uniform"], summary["held_out_gain"], summary["best_theta_gain_in_sample"]
    q = summary["plan_preference_held_out_gain"]

    def rel(x: dict[str, float]) -> str:
        return f" ({x['relative']:+.0%} of uniform)" if "relative" in x else ""

    lines = [
        f"{summary['decisions']} decisions with a choice, {summary['mean_active']:.1f} active "
        f"plans on average; our goals in the {horizon / 10:g} s after the choice:",
        f"  uniform choice         {u['mean']:.3f} ± {u['ci95']:.3f}",
        f"  best fixed theta {tuple(round(w) for w in summary['best_theta'])}: "
        f"{b['mean']:+.3f} ± {b['ci95']:.3f}{rel(b)} in sample",
        f"  theta chosen on the other half: {h['mean']:+.3f} ± {h['ci95']:.3f}{rel(h)} "
        "held out",
        f"  best plan by the other half's advantages: {q['mean']:+.3f} ± {q['ci95']:.3f}"
        f"{rel(q)} held out",
        "  (the worth of one decision, the later ones uniform; a policy changes them all and"
        " can gain more: compare fixed thetas over whole matches)",
        "  plan advantage over the plans active with it (most and least):",
    ]
    items = [(k, v) for k, v in summary["plans"].items() if v["n"] >= MIN_PLAN_SAMPLES]
    if not items:
        most = max((v["n"] for v in summary["plans"].values()), default=0)
        lines.append(f"    none listed: no plan was active at {MIN_PLAN_SAMPLES} or more "
                     f"decisions (the most: {most} of {summary['decisions']}); run more "
                     f"--decisions or --seeds to list them")
    half = max(top, 0) // 2
    shown = items[:half] + items[len(items) - half:] if len(items) > top else items
    for name, v in shown:
        lines.append(f"    {name:36s} n={v['n']:4d} {v['mean']:+.3f} ± {v['ci95']:.3f}")
    return "\n".join(lines)
