"""The plan lifecycle: start, stage transitions, every way a plan ends, and real runs."""

from dataclasses import replace

import numpy as np
import pytest
from plan_states import build_state

from psp_ros.experiments.match import Match
from psp_ros.plans import compile_plan, parse_plans
from psp_ros.plans.executor import PlanEnd, PlanExecutor
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee, derive_streams
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, CommandKind, Commands, PlayMode
from psp_ros.skills import TeamView
from psp_ros.teams.non_planning import NonPlanningTeam
from psp_ros.teams.planning import PlanningTeam, load_planning_config

PLAN = """
(define (two_stage)
  (:plan_precondition (and (play_mode play_on) (ball_owner ours)))
  ((:agentnumber 2)
   (role passer (closest_to ball))
   (role receiver (closest_to (point 20 0))))
  ((:stagenumber 2)
   (:stage_1_success (ball_owner receiver))
   (:stage_1_failure (ball_owner theirs))
   (:stage_1_else (> (stage_cycles) 40))
   (:action1 (pass passer receiver))
   (:action2 (intercept receiver)))
  ((:stage_2_precondition (> (ball_x) 5))
   (:stage_2_success (> (ball_x) 30))
   (:stage_2_failure (ball_owner theirs))
   (:stage_2_else (> (stage_cycles) 60))
   (:action1 (dribble receiver (point 35 0)))))
"""


@pytest.fixture
def executor() -> PlanExecutor:
    cfg = load_sim_config()
    plans = [compile_plan(p, cfg.pitch) for p in parse_plans(PLAN, "two_stage.plan")]
    return PlanExecutor(plans, stage_timeout_cycles=50)


def _start(executor: PlanExecutor):
    state = build_state({3: (0.0, 0.0), 8: (18.0, 1.0)}, ball=(0.5, 0.0), owner=3)
    active = executor.active(state)
    assert [i for i, _ in active] == [0]
    index, binding = active[0]
    assert binding == {"passer": 3, "receiver": 8}
    return executor.start(index, binding, state), state


def test_start_maps_roles_and_fixes_stage_one(executor):
    run, _ = _start(executor)
    assert run.stage == 0 and run.actions is not None
    assert run.players().nonzero()[0].tolist() == [3, 8]


def test_success_moves_to_the_next_stage_which_waits_for_its_precondition(executor):
    run, state = _start(executor)
    state.cycle, state.ball_owner = 5, 8  # the receiver has it, ball still at x = 0.5
    assert executor.advance(run, state) is None
    assert run.stage == 1 and run.stages_done == 1
    assert run.actions is None  # stage 2 waits for ball_x > 5
    state.cycle, state.ball_pos = 6, np.array([6.0, 0.0])
    assert executor.advance(run, state) is None and run.actions is not None
    state.cycle, state.ball_pos = 7, np.array([31.0, 0.0])
    assert executor.advance(run, state) is PlanEnd.SUCCEEDED


@pytest.mark.parametrize(
    ("change", "end"),
    [
        ({"ball_owner": N_PER_TEAM + 2}, PlanEnd.LOST_BALL),
        ({"play_mode": PlayMode.KICK_IN_RIGHT}, PlanEnd.RESTART),
        ({"play_mode": PlayMode.GOAL_LEFT}, PlanEnd.SCORED),
        ({"cycle": 41}, PlanEnd.ABANDONED),  # the else time-out of stage 1
    ],
)
def test_every_way_a_plan_ends(executor, change, end):
    run, state = _start(executor)
    state = replace(state, **change)
    assert executor.advance(run, state) is end


def test_failure_condition_aborts(executor):
    run, state = _start(executor)
    # Failure is checked after LOST_BALL in open play, so use our set piece: a kick-in
    # for us right after they touched the ball counts as their possession.
    state = replace(state, play_mode=PlayMode.KICK_IN_LEFT, ball_owner=N_PER_TEAM + 1)
    assert executor.advance(run, state) is PlanEnd.FAILED


def test_stage_time_out_prevents_deadlock():
    cfg = load_sim_config()
    text = PLAN.replace("(:stage_1_else (> (stage_cycles) 40))", "")
    plans = [compile_plan(p, cfg.pitch) for p in parse_plans(text, "t.plan")]
    ex = PlanExecutor(plans, stage_timeout_cycles=30)
    run, state = _start(ex)
    assert ex.advance(run, replace(state, cycle=30)) is None
    assert ex.advance(run, replace(state, cycle=31)) is PlanEnd.TIMED_OUT


def test_the_mapped_players_carry_out_the_stage(executor):
    """In the real world: the passer kicks toward the receiver, who runs to the ball."""
    cfg = load_sim_config()
    run, state = _start(executor)
    ref = Referee(cfg, np.random.default_rng(0))
    ref.set_situation(PlayMode.PLAY_ON, state.pos, state.heading, state.ball_pos,
                      ball_owner=3)
    team = NonPlanningTeam(cfg, np.random.default_rng(0))
    ends = []
    for _ in range(120):
        s = ref.state()
        if run is not None:
            end = executor.advance(run, s)
            if end is not None:
                ends.append(end)
                run = None
        view = TeamView.build(s, cfg)
        orders = team.individual_orders(view, None if run is None else run.players())
        if run is not None:
            executor.command(run, view, orders)
        cmd = Commands.idle(N_PLAYERS)
        left = orders.finish(view)
        cmd.kind[:N_PER_TEAM], cmd.power[:N_PER_TEAM] = left.kind, left.power
        cmd.direction[:N_PER_TEAM] = left.direction
        ref.step(cmd)
        if ends:
            break
    assert ends == [PlanEnd.SUCCEEDED]
    assert ref.physics.ball_pos[0] > 30.0


def test_planning_team_decides_and_runs_plans_in_a_match():
    """Every plan of the example pool parses, and over a match the team starts plans,
    advances stages and ends them for the documented reasons."""
    cfg = load_sim_config()
    planning = replace(load_planning_config(), pool="plans/examples", chooser="random")
    _, home_rng, _ = derive_streams(3, 3)
    team = PlanningTeam(cfg, home_rng, planning=planning)
    Match(team, "opp_a", cfg, 3).run(3000)
    st = team.stats
    assert sum(st.chosen.values()) >= 10
    assert st.stages_done > 0
    # Plans end for several of the documented reasons (this match: lost_ball 30,
    # shot_chance 10, failed 8, restart 1), and every started plan has ended or runs.
    assert {"lost_ball", "failed", "shot_chance"} <= set(st.endings)
    ended = sum(st.endings.values())
    assert ended == sum(st.chosen.values()) - (team.run is not None)
    assert st.choices > 0  # some decisions had more than one active plan


def _shot_executor(shot_range: float | None) -> PlanExecutor:
    cfg = load_sim_config()
    plans = [compile_plan(p, cfg.pitch) for p in parse_plans(PLAN, "two_stage.plan")]
    return PlanExecutor(plans, stage_timeout_cycles=50, shot_range=shot_range,
                        goal_x=cfg.pitch.half_length,
                        kickable_distance=cfg.physics.kickable_distance)


@pytest.mark.parametrize(("holder", "ball", "shot_range", "end"), [
    ((36.0, 5.0), (36.5, 5.0), 22.0, PlanEnd.SHOT_CHANCE),  # 16.8 m from goal, at his feet
    ((36.0, 5.0), (36.5, 5.0), None, None),  # the rule switched off
    ((25.0, 5.0), (25.5, 5.0), 22.0, None),  # 27.5 m: out of range, the plan goes on
    ((36.0, 5.0), (38.0, 5.0), 22.0, None),  # 2 m away: a ball in flight, not a chance
])
def test_a_plan_gives_way_at_a_shot_chance(holder, ball, shot_range, end):
    ex = _shot_executor(shot_range)
    run, state = _start(ex)
    state = build_state({3: (0.0, 0.0), 8: holder}, ball=ball, owner=8)
    state.cycle = 5  # stage 1 succeeded (the receiver has it) before the chance is seen
    assert ex.advance(run, state) is end
    assert run.stages_done == 1
    assert ex.shot_chance(state) is (end is PlanEnd.SHOT_CHANCE)


def test_no_plan_starts_at_a_shot_chance_and_the_skills_shoot():
    cfg = load_sim_config()
    planning = replace(load_planning_config(), chooser="random")
    team = PlanningTeam(cfg, np.random.default_rng(1), planning=planning)
    state = build_state({9: (40.0, 2.0)}, ball=(40.6, 2.0), owner=9)
    team.act(state)
    assert team.run is None and team.stats.choices == 0 and not team.stats.chosen
    # The holder shoots: the individual skill's kick, hard, toward the goal.
    cmd = team.act(state)
    assert cmd.kind[9] == CommandKind.KICK and cmd.power[9] > 90.0
    assert abs(float(cmd.direction[9]) - float(np.arctan2(-2.0, 52.5 - 40.6))) < 0.3
