"""Running a plan: the lifecycle of Sect. 3 of the paper, on top of the individual skills.

active (precondition holds, roles mapped) -> running -> stages in order. Every cycle,
for the current stage: success moves to the next stage (after the last one the plan
has succeeded), failure aborts it, else abandons it (docs/plan-language.md); a stage
that runs longer than ``stage_timeout_cycles`` is abandoned too, so no plan deadlocks.
A plan also ends when the ball is lost to the opponents or play stops for a restart,
and when one of ours has the ball within ``shot_range`` of the opponent goal: a plan
builds an attack to create a shot, so it gives way to the individual skills, which
shoot there (as the non-planning team does), rather than make its player pass a
chance away or dribble on.
Until its precondition holds, a stage waits with its roles on individual skills; once
it holds, the stage's action targets are fixed and the mapped players carry them out
through the skills. Players outside the plan keep their individual skills.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from psp_ros.plans.eval import CompiledPlan, ResolvedAction, active_bindings
from psp_ros.plans.nodes import ActionKind
from psp_ros.sim.config import PhysicsConfig, Pitch
from psp_ros.sim.state import N_PER_TEAM, PlayMode, WorldState
from psp_ros.skills import Orders, TeamView, dribble, kick_to, mark_point, shot_target

_DEFAULT_PITCH, _DEFAULT_PHYSICS = Pitch(), PhysicsConfig()  # rcssserver's sizes

# The play modes during which a plan may run: open play and our own set pieces.
_RUNNING_MODES = frozenset({PlayMode.PLAY_ON, PlayMode.KICK_OFF_LEFT, PlayMode.KICK_IN_LEFT,
                            PlayMode.CORNER_KICK_LEFT, PlayMode.GOAL_KICK_LEFT})


class PlanEnd(enum.Enum):
    """Why a plan stopped running."""

    SUCCEEDED = "succeeded"  # the last stage's success condition held
    FAILED = "failed"  # a stage's failure condition held
    ABANDONED = "abandoned"  # a stage's else condition held
    TIMED_OUT = "timed_out"  # a stage ran past stage_timeout_cycles
    LOST_BALL = "lost_ball"  # the opponents touched the ball
    SCORED = "scored"  # we scored while it ran
    SHOT_CHANCE = "shot_chance"  # one of ours has the ball in shooting range
    RESTART = "restart"  # play stopped (out of play, their set piece, goal against)


@dataclass(slots=True)
class PlanRun:
    """A running plan: which one, who plays which role, where it is."""

    index: int  # position of the plan in the pool
    plan: CompiledPlan
    binding: dict[str, int]  # role -> player index 0..10
    start_cycle: int
    stage: int = 0  # 0-based index of the current stage
    stage_start: int = 0  # cycle at which the current stage began
    actions: tuple[ResolvedAction, ...] | None = None  # fixed once the stage starts
    stages_done: int = 0
    passed: set[str] = field(default_factory=set)  # roles whose pass of this stage left

    @property
    def name(self) -> str:
        return self.plan.name

    def players(self) -> np.ndarray:
        """(11,) bool: the players this plan is directing now (its stage has started)."""
        mask = np.zeros(N_PER_TEAM, dtype=bool)
        if self.actions is not None:
            for a in self.actions:
                mask[a.player] = True
        return mask


class PlanExecutor:
    """Starts, advances and carries out plans of one pool (compiled for one pitch)."""

    def __init__(self, plans: Sequence[CompiledPlan], stage_timeout_cycles: int = 100,
                 pass_speed: float = 0.9, shot_range: float | None = None,
                 goal_x: float = _DEFAULT_PITCH.half_length,
                 kickable_distance: float = _DEFAULT_PHYSICS.kickable_distance) -> None:
        if stage_timeout_cycles <= 0:
            raise ValueError("stage_timeout_cycles must be > 0")
        if shot_range is not None and shot_range <= 0:
            raise ValueError("shot_range must be > 0 (or None: plans never give way)")
        self.plans = tuple(plans)
        self.stage_timeout = stage_timeout_cycles
        self.pass_speed = pass_speed
        self.shot_range = shot_range
        self.goal_x = goal_x
        self.kickable_distance = kickable_distance

    def active(self, state: WorldState) -> list[tuple[int, dict[str, int]]]:
        """(plan index, role binding) of every plan active in ``state`` (our frame)."""
        return active_bindings(self.plans, state)

    def start(self, index: int, binding: dict[str, int], state: WorldState) -> PlanRun:
        run = PlanRun(index, self.plans[index], dict(binding), state.cycle,
                      stage_start=state.cycle)
        self._try_start_stage(run, state)
        return run

    def advance(self, run: PlanRun, state: WorldState) -> PlanEnd | None:
        """Move ``run`` on by one cycle of ``state``; returns why it ended, or None."""
        if state.play_mode is PlayMode.GOAL_LEFT:
            return PlanEnd.SCORED
        if state.play_mode not in _RUNNING_MODES:
            return PlanEnd.RESTART
        if state.play_mode is PlayMode.PLAY_ON and state.ball_owner >= N_PER_TEAM:
            # (At our set pieces the last touch is theirs: that is why we have the ball.)
            return PlanEnd.LOST_BALL
        stage = run.plan.stages[run.stage]
        ctx = run.plan.context(state, run.binding, state.cycle - run.stage_start)
        if stage.success(ctx):
            run.stages_done += 1
            if run.stage + 1 == len(run.plan.stages):
                return PlanEnd.SUCCEEDED
            run.stage += 1
            run.stage_start = state.cycle
            run.actions = None
            run.passed.clear()
        elif stage.failure(ctx):
            return PlanEnd.FAILED
        elif stage.else_(ctx):
            return PlanEnd.ABANDONED
        elif state.cycle - run.stage_start > self.stage_timeout:
            return PlanEnd.TIMED_OUT
        if self.shot_chance(state):  # after the stage checks: a stage it completed counts
            return PlanEnd.SHOT_CHANCE
        if run.actions is None:
            self._try_start_stage(run, state)
        return None

    def shot_chance(self, state: WorldState) -> bool:
        """In open play, one of ours has the ball at his feet within ``shot_range`` of
        the goal (never, with ``shot_range`` None): no plan runs or starts then."""
        if self.shot_range is None or state.play_mode is not PlayMode.PLAY_ON:
            return False
        owner = state.ball_owner
        if not 0 <= owner < N_PER_TEAM:
            return False
        bx, by = float(state.ball_pos[0]), float(state.ball_pos[1])
        if (self.goal_x - bx) ** 2 + by ** 2 >= self.shot_range ** 2:
            return False
        dx, dy = float(state.pos[owner, 0]) - bx, float(state.pos[owner, 1]) - by
        return dx * dx + dy * dy <= self.kickable_distance ** 2

    def _try_start_stage(self, run: PlanRun, state: WorldState) -> None:
        stage = run.plan.stages[run.stage]
        ctx = run.plan.context(state, run.binding, state.cycle - run.stage_start)
        if stage.precondition(ctx):
            run.actions = stage.resolve(ctx)

    def command(self, run: PlanRun, view: TeamView, orders: Orders,
                only: int | None = None) -> None:
        """Write the orders of the players the running stage directs.

        With ``only`` (a player index), only that player's orders need be right (a
        player node's copy of the team, ``act_for``): the others' skills are skipped,
        but what the run remembers still happens for all of them (a pass that leaves
        marks its role as gone), so every copy's run moves on alike.
        """
        if run.actions is None:
            return
        s = view.state
        done: set[int] = set()
        for a in run.actions:
            i = a.player
            if i in done:  # "pass and go": the move applies once the pass has left
                continue
            kickable = bool(view.kickable[i])
            kind = a.kind
            if only is not None and i != only:
                if kind is ActionKind.PASS and kickable:
                    run.passed.add(a.role)
                continue
            if kind is ActionKind.PASS:
                if a.role in run.passed:
                    continue  # gone: a following move (pass and go), else individual skills
                if kickable:
                    # To a role: where the receiver is now (he was told to intercept).
                    target = s.pos[a.receiver] if a.receiver is not None else a.target
                    kick_to(view, i, target, self.pass_speed, orders.cmd)
                    run.passed.add(a.role)
                    orders.written(i)
                else:
                    orders.go(i, view.intercept_point(i))  # get the ball first
            elif kind in (ActionKind.DRIBBLE, ActionKind.SHOOT):
                if not kickable:
                    orders.go(i, view.intercept_point(i))
                elif kind is ActionKind.DRIBBLE:
                    dribble(view, i, a.target, orders.cmd)
                    orders.written(i)
                else:
                    aim = a.target if a.target is not None else shot_target(view)
                    kick_to(view, i, aim, view.cfg.physics.ball_speed_max, orders.cmd)
                    orders.written(i)
            elif kind is ActionKind.MOVE:
                orders.go(i, a.target, tolerance=0.5)
            elif kind is ActionKind.INTERCEPT:
                orders.go(i, view.intercept_point(i))
            elif kind is ActionKind.MARK:
                orders.go(i, mark_point(view, a.opponent), tolerance=0.5)
            elif kind is ActionKind.HOLD:
                orders.cmd.set(i, 0)
                orders.written(i)
            done.add(i)

