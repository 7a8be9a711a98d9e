"""Planning teams: PSP (learned plan choice) and planning without learning (random choice).

A planning team is the individual-skills team plus a plan pool, a plan executor and a
chooser. Everything that decides *which plan* runs reads only the shared part of the
world (``shared``: the referee's announced state), so eleven copies of the team, one per
player, take the same decisions from the same seed without talking to each other; the
individual skills may read each player's own, possibly noisy, observation.

Decision points: no plan is running, play is on (or it is our set piece), our team has
the ball (the referee's ``ball_owner``), and ``retry_cycles`` have passed since the last
plan ended or since no plan was active. With one active plan it runs without a choice;
with several, the chooser picks one from their features.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from psp_ros.config import config_dir, from_mapping, load_yaml, require
from psp_ros.learning import (
    LearnerConfig,
    PoolIdentity,
    PSPLearner,
    decision_uniform,
    load_checkpoint,
    load_learner_config,
    save_checkpoint,
)
from psp_ros.plans import PlanPool, compile_plan, features_of, load_pool
from psp_ros.plans.executor import PlanEnd, PlanExecutor, PlanRun
from psp_ros.plans.features import FEATURE_DEFINITION, feature_count_problem
from psp_ros.sim.config import SimConfig
from psp_ros.sim.state import N_PER_TEAM, Commands, PlayMode, WorldState
from psp_ros.skills import Orders, TeamView
from psp_ros.teams.base import register
from psp_ros.teams.non_planning import OUR_SET_PIECES, SkillTeam

CHOOSERS = ("learn", "random")


@dataclass(frozen=True, slots=True)
class PlanningConfig:
    """How a planning team decides; the learner's own settings are in LearnerConfig."""

    # Plan pool: a directory (or .plan file); a relative path is taken from config/.
    pool: str = "plans/pool30"
    # "learn": PSP (Boltzmann policy + GPOMDP); "random": uniform among the active plans
    # (the paper's planning without learning).
    chooser: str = "learn"
    # A stage running longer than this is abandoned (cycles), so no plan deadlocks.
    stage_timeout_cycles: int = 100
    # Cycles to wait before looking for a plan again after one ended or none was active.
    retry_cycles: int = 5
    # Close the learner's episode after every goal (its trace z restarts at kick-off).
    end_episode_on_goal: bool = True
    # A running plan gives way to the individual skills (which shoot) when one of ours
    # has the ball within this distance (m) of the opponent goal; null: never.
    shot_range: float | None = 22.0

    def __post_init__(self) -> None:
        require(self.chooser in CHOOSERS,
                f"planning.chooser must be one of {', '.join(CHOOSERS)}, got {self.chooser!r}")
        require(self.stage_timeout_cycles > 0, "planning.stage_timeout_cycles must be > 0")
        require(self.retry_cycles >= 1, "planning.retry_cycles must be >= 1")
        require(self.shot_range is None or self.shot_range > 0,
                "planning.shot_range must be > 0 (or null: never)")

    def pool_path(self) -> Path:
        p = Path(self.pool)
        return p if p.is_absolute() else config_dir() / p


def load_planning_config(source: str | Path | dict[str, Any] | None = None) -> PlanningConfig:
    """PlanningConfig from YAML (default config/planning.yaml) or a mapping."""
    if isinstance(source, dict):
        return from_mapping(PlanningConfig, source, "planning")
    path = config_dir() / "planning.yaml" if source is None else Path(source)
    return from_mapping(PlanningConfig, load_yaml(path), str(path))


class Chooser(Protocol):
    """What a planning team needs of a plan chooser (PSPLearner is the learning one)."""

    def decide(self, features: np.ndarray) -> int: ...
    def reward(self, r: float) -> None: ...
    def end_episode(self) -> None: ...
    @property
    def decisions(self) -> int: ...
    @property
    def theta(self) -> np.ndarray: ...
    def state_digest(self) -> str: ...


class RandomChooser:
    """Uniform choice among the active plans from the shared stream u(seed, k)."""

    def __init__(self, seed: int, n_features: int = 3) -> None:
        self.seed = seed
        self._decisions = 0
        self._theta = np.zeros(n_features)

    def decide(self, features: np.ndarray) -> int:
        n = len(features)
        if n == 0:
            raise ValueError("decide() needs at least one active plan")
        u = decision_uniform(self.seed, self._decisions)
        self._decisions += 1
        return min(int(u * n), n - 1)

    def reward(self, r: float) -> None:
        """Random choice learns nothing."""

    def end_episode(self) -> None:
        """Random choice keeps no trace."""

    @property
    def decisions(self) -> int:
        return self._decisions

    @property
    def theta(self) -> np.ndarray:
        return self._theta

    def state_digest(self) -> str:
        return f"random:{self.seed}:{self._decisions}"


@dataclass(frozen=True, slots=True)
class PlanningStatus:
    """Where a planning team's learner stands after its latest decision: what a player
    publishes on PlanStatus, for monitoring that the 11 copies agree (nothing learns
    from it)."""

    decision_index: int  # decisions taken so far by the chooser
    plan_id: int  # index of the running plan in the plan pool, -1 when none runs
    plan_name: str  # name of the running plan, "" when none runs
    stage: int  # index of the running stage of that plan, -1 when none runs
    theta: tuple[float, ...]  # the policy weights, one per plan feature (dimensionless)
    digest: str  # hex digest of the learner state (theta, decision index, running plan)
    # Who plays which role of the running plan, "ROLE=UNUM" (uniform numbers 1..11),
    # in the plan's binding order; () when none runs.
    roles: tuple[str, ...] = ()


@dataclass(slots=True)
class PlanStats:
    """What the planner did, for summaries and tests."""

    chosen: Counter = field(default_factory=Counter)  # plan name -> times started
    endings: Counter = field(default_factory=Counter)  # PlanEnd value -> count
    by_plan: Counter = field(default_factory=Counter)  # (plan name, PlanEnd value) -> count
    stages_done: int = 0
    choices: int = 0  # decisions with more than one active plan
    active_sizes: list[int] = field(default_factory=list)


#: PlanningTeam._active_plans's last answer: (state, (pool, pitch), active, features).
_last_active: list[tuple[WorldState, tuple[str, object], list, np.ndarray | None] | None] = [None]


class FeatureCountError(ValueError):
    """A learner's settings give theta another length than a plan's features (the
    caller that knows the settings' file names it)."""


class PlanningTeam(SkillTeam):
    """Individual skills + plans from a pool, chosen by a learner or at random."""

    def __init__(self, config: SimConfig, rng: np.random.Generator,
                 planning: PlanningConfig | None = None, learner: LearnerConfig | None = None,
                 pool: PlanPool | None = None, chooser: Chooser | None = None,
                 policy: str | Path | None = None, reset_trace: bool = False) -> None:
        super().__init__(config, rng)
        self.planning = planning or load_planning_config()
        self.learner_config = learner or load_learner_config(config_dir() / "learning.yaml")
        problem = feature_count_problem(self.learner_config.n_features)
        if problem and self.planning.chooser == "learn":  # a random choice reads no theta
            raise FeatureCountError(problem)
        self.pool = pool if pool is not None else load_pool(self.planning.pool_path())
        self.compiled = [compile_plan(p, config.pitch) for p in self.pool]
        self.executor = self._executor()
        # Every copy of the team draws the same seed from the same (shared-seed) stream.
        self.seed = int(rng.integers(0, 2**62))
        if chooser is not None:
            self.chooser = chooser
        elif policy is not None:
            if self.planning.chooser != "learn":
                raise ValueError("a saved policy needs a learning team (psp), not random plans")
            # The legacy policy: theta and the learner state continue from the file, in
            # this pool (theta weights features, so it transfers between pools), with
            # this run's learner settings (config/learning.yaml unless given) and this
            # run's seed for the plan-choice draws.
            self.chooser = load_checkpoint(
                policy, pool=self.pool_identity, feature_definition=FEATURE_DEFINITION,
                reset_estimator=reset_trace, config=self.learner_config, seed=self.seed,
            ).learner
        elif self.planning.chooser == "learn":
            self.chooser = PSPLearner(self.learner_config, self.seed)
        else:
            self.chooser = RandomChooser(self.seed, self.learner_config.n_features)
        self.run: PlanRun | None = None
        self.next_decision = 0
        self.stats = PlanStats()

    def _executor(self) -> PlanExecutor:
        return PlanExecutor(self.compiled, self.planning.stage_timeout_cycles,
                            shot_range=self.planning.shot_range,
                            goal_x=self.cfg.pitch.half_length,
                            kickable_distance=self.cfg.physics.kickable_distance)

    # --- pickling (experiment checkpoints): compiled plans are closures -------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        del state["compiled"], state["executor"]
        if self.run is not None:
            state["run"] = replace(self.run, plan=None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        rebuilt = "compiled" in state  # load_state: this copy's own compiled pool
        self.__dict__.update(state)
        if not rebuilt:
            self.compiled = [compile_plan(p, self.cfg.pitch) for p in self.pool]
            self.executor = self._executor()
        if self.run is not None:
            self.run.plan = self.compiled[self.run.index]

    #: A checkpoint (``save_state``) leaves out the plan pool and its compiled plans (a
    #: copy loads and compiles the same pool): ~120 KB and ~35 ms a save less.
    REBUILT = ("pool", "compiled", "executor")

    @property
    def pool_identity(self) -> PoolIdentity:
        return PoolIdentity(self.pool.name, self.pool.identity)

    def save_policy(self, path: str | Path) -> None:
        """Write the legacy policy (theta, learner state, pool identity, feature definition)."""
        if not isinstance(self.chooser, PSPLearner):
            raise ValueError("only a learning team (chooser: learn) has a policy to save")
        save_checkpoint(path, self.chooser, pool=self.pool_identity,
                        feature_definition=FEATURE_DEFINITION)

    # --- the shared part: decisions and learning ------------------------------------
    def observe(self, shared: WorldState) -> None:
        """Reward, plan progress and decisions from the shared state (call once a cycle)."""
        self.chooser.reward(shared.reward)
        goal = shared.play_mode in (PlayMode.GOAL_LEFT, PlayMode.GOAL_RIGHT)
        if goal and shared.mode_cycle == shared.cycle and self.planning.end_episode_on_goal:
            self.chooser.end_episode()
        if self.run is not None:
            end = self.executor.advance(self.run, shared)
            if end is not None:
                self._finish(end, shared.cycle)
        if self.run is None and shared.cycle >= self.next_decision and self.may_decide(shared):
            self._decide(shared)

    def may_decide(self, shared: WorldState) -> bool:
        """Whether a team without a running plan chooses one in ``shared``: at a decision
        point, unless one of ours is in shooting range (then the skills shoot)."""
        return self.is_decision_point(shared) and not self.executor.shot_chance(shared)

    @staticmethod
    def is_decision_point(shared: WorldState) -> bool:
        if shared.play_mode in OUR_SET_PIECES:
            return True
        return shared.play_mode is PlayMode.PLAY_ON and 0 <= shared.ball_owner < N_PER_TEAM

    def _decide(self, shared: WorldState) -> None:
        active, feats = self._active_plans(shared)
        if not active:
            self.next_decision = shared.cycle + self.planning.retry_cycles
            return
        k = self.chooser.decide(feats)
        index, binding = active[k]
        self.run = self.executor.start(index, binding, shared)
        self.stats.chosen[self.run.name] += 1
        self.stats.active_sizes.append(len(active))
        self.stats.choices += len(active) > 1

    def _active_plans(self, shared: WorldState
                      ) -> tuple[list[tuple[int, dict[str, int]]], np.ndarray | None]:
        """The active plans' (index, binding) and their features (None if none is).

        Both depend only on the state, the pool and the pitch. The eleven player nodes
        of one process decide on the same state object at the same cycle, each with
        its own copy of the team: the first computes them, the others read them
        (``_last_active``; read-only: the chooser reads the features, a started run
        copies its binding). Each copy's learner still makes its own choice.
        """
        key = (self.pool.identity, self.cfg.pitch)
        last = _last_active[0]
        if last is not None and last[0] is shared and last[1] == key:
            return last[2], last[3]
        active = self.executor.active(shared)
        feats = np.array([features_of(self.compiled[i], shared, b) for i, b in active]) \
            if active else None
        _last_active[0] = (shared, key, active, feats)  # holds the state: its id stays its
        return active, feats

    def _finish(self, end: PlanEnd, cycle: int) -> None:
        assert self.run is not None
        self.stats.endings[end.value] += 1
        self.stats.by_plan[self.run.name, end.value] += 1
        self.stats.stages_done += self.run.stages_done
        self.run = None
        self.next_decision = cycle + self.planning.retry_cycles

    # --- acting -----------------------------------------------------------------------
    def act(self, obs: WorldState, shared: WorldState | None = None) -> Commands:
        """Commands for the 11 players; ``shared`` (default ``obs``) drives the decisions."""
        view, orders = self._orders(obs, shared, None)
        return orders.finish(view)

    def act_for(self, obs: WorldState, i: int, shared: WorldState | None = None
                ) -> tuple[int, float, float]:
        view, orders = self._orders(obs, shared, i)
        return orders.finish_one(view, i)

    def _orders(self, obs: WorldState, shared: WorldState | None, only: int | None
                ) -> tuple[TeamView, Orders]:
        # Learning, decisions and plan progress are the whole team's, whoever asks: every
        # copy moves on alike. The individual skills and the plan's stage orders skip
        # what ``only`` does not need, but a pass that leaves marks its role as gone in
        # every copy.
        self.observe(obs if shared is None else shared)
        view = TeamView.build(obs, self.cfg)
        directed = None if self.run is None else self.run.players()
        orders = self.individual_orders(view, directed, only)
        if self.run is not None:
            self.executor.command(self.run, view, orders, only)
        return view, orders

    def status(self) -> PlanningStatus:
        """What a player publishes on PlanStatus (monitoring only: nothing learns from it)."""
        run = self.run
        return PlanningStatus(
            decision_index=int(self.chooser.decisions),
            plan_id=-1 if run is None else int(run.index),
            plan_name="" if run is None else str(run.name),
            stage=-1 if run is None else int(run.stage),
            theta=tuple(float(w) for w in self.chooser.theta),
            digest=self.chooser.state_digest(),
            roles=() if run is None else tuple(f"{role}={index + 1}"
                                               for role, index in run.binding.items()),
        )

    def reset(self) -> None:
        self.run = None
        self.next_decision = 0


@register("psp")
class PSPTeam(PlanningTeam):
    """Policy Search Planning: the plan choice is learned (config/planning.yaml, learning.yaml)."""

    def __init__(self, config: SimConfig, rng: np.random.Generator, **kwargs: Any) -> None:
        planning = kwargs.pop("planning", None) or load_planning_config()
        super().__init__(config, rng, planning=replace(planning, chooser="learn"), **kwargs)


@register("random-plans")
class RandomPlansTeam(PlanningTeam):
    """Planning without learning: a uniformly random choice among the active plans."""

    def __init__(self, config: SimConfig, rng: np.random.Generator, **kwargs: Any) -> None:
        planning = kwargs.pop("planning", None) or load_planning_config()
        super().__init__(config, rng, planning=replace(planning, chooser="random"), **kwargs)
