"""Every plan of pool45 (which holds pool30) runs: from a state where its precondition
holds, its roles are mapped and its stages advance in the real world.

The opponents stand where the start state put them and do not move: this checks the
plan's own mechanics (a stage whose condition can never hold, a role bound twice), not
whether it beats a defence. That is what plan-values and --plan-stats measure, and a
hard press (opp_a's on the wings) stops some plans from every start.
"""

from collections import defaultdict
from dataclasses import replace

import numpy as np
import pytest
from plan_states import build_state, midfield_state

from psp_ros.experiments.match import Match
from psp_ros.plans import compile_plan, load_pool
from psp_ros.plans.executor import PlanEnd
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import Referee, derive_streams
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, Commands, PlayMode, WorldState
from psp_ros.teams.non_planning import OUR_SET_PIECES
from psp_ros.teams.opponents import OppA, OppB
from psp_ros.teams.planning import PlanningTeam, load_planning_config

POOL = load_pool("config/plans/pool45")
OPPONENT_SHAPES = (OppA.style, OppB.style)  # formations of the hand-built starts
SET_PIECES = [(PlayMode.KICK_IN_LEFT, (10.0, 34.0)), (PlayMode.KICK_IN_LEFT, (-20.0, -34.0)),
              (PlayMode.CORNER_KICK_LEFT, (51.5, 33.0)), (PlayMode.CORNER_KICK_LEFT, (51.5, -33.0)),
              (PlayMode.GOAL_KICK_LEFT, (-47.0, 9.16)), (PlayMode.KICK_OFF_LEFT, (0.0, 0.0))]
TRIES = 10  # start states tried per plan; at least one run must advance a stage


@pytest.fixture(scope="module")
def starts() -> dict[str, list[WorldState]]:
    """Situations from real matches in which each plan was active (found by a
    random-plans team playing both opponents)."""
    cfg = load_sim_config()
    found: dict[str, list[WorldState]] = defaultdict(list)
    for away, seed in (("opp_a", 1), ("opp_b", 2), ("opp_a", 3), ("opp_b", 4), ("opp_a", 5),
                       ("opp_b", 6)):
        planning = replace(load_planning_config(), pool="plans/pool45", chooser="random")
        team = PlanningTeam(cfg, derive_streams(seed, 3)[1], planning=planning)
        match = Match(team, away, cfg, seed)
        for cycle in range(6000):
            state = match.step()
            set_piece = state.play_mode in OUR_SET_PIECES
            if (cycle % 3 and not set_piece) or team.run is not None:
                continue
            # Only states where a team decides: a plan active on a loose ball, or at a
            # shot chance (where the skills shoot), would not be started from them.
            if not team.may_decide(state):
                continue
            for i, _ in team.executor.active(state):
                name = team.pool.plans[i].name
                if len(found[name]) < TRIES:
                    found[name].append(state.copy())
    # Plans that real matches rarely set up (corners, overlaps, wide possession) get
    # hand-built starts too: both teams in formation around the ball, which our nearest
    # player has, over a grid of the pitch, and our set pieces at their spots.
    compiled = [compile_plan(p, cfg.pitch) for p in POOL]
    synthetic = [midfield_state((x, y), style) for style in OPPONENT_SHAPES
                 for x in range(-30, 45, 8) for y in range(-28, 29, 7)]
    # ... and the same with our carrier under pressure: their nearest player 3 m from
    # the ball, on its goal side (plans that switch play away from a press need it).
    for state in list(synthetic):
        pressed = state.copy()
        nearest = N_PER_TEAM + int(np.argmin(np.linalg.norm(
            pressed.pos[N_PER_TEAM:] - pressed.ball_pos, axis=1)))
        pressed.pos[nearest] = pressed.ball_pos + np.array([3.0, 0.0])
        synthetic.append(pressed)
    for mode, ball in SET_PIECES:
        base = midfield_state((0.0, 0.0), OppA.style)
        synthetic.append(build_state(dict(enumerate(map(tuple, base.pos))), ball,
                                     N_PER_TEAM + 5, mode))
    for state in synthetic:
        for plan in compiled:
            if len(found[plan.name]) < TRIES and plan.activate(state) is not None:
                found[plan.name].append(state)
    return found


def _run_plan(name: str, start: WorldState, seed: int
              ) -> tuple[dict, int, PlanEnd | None]:
    """Put the world in ``start``, let a one-plan team start it against opponents
    standing still, and play until it ends."""
    cfg = load_sim_config()
    index = POOL.index(name)
    pool = replace(POOL, plans=(POOL.plans[index],))
    team = PlanningTeam(cfg, np.random.default_rng(seed), pool=pool,
                        planning=replace(load_planning_config(), chooser="random"))
    ref = Referee(cfg, np.random.default_rng(seed))
    ref.set_situation(start.play_mode, start.pos, start.heading, start.ball_pos, start.ball_vel,
                      start.vel, start.ball_owner)
    ref.cycle = ref.mode_cycle = start.cycle
    state, binding, stages = ref.state(), {}, 0
    for _ in range(800):
        left = team.act(state)
        cmd = Commands.idle(N_PLAYERS)
        for arr, ours in ((cmd.kind, left.kind), (cmd.power, left.power),
                          (cmd.direction, left.direction)):
            arr[:N_PER_TEAM] = ours  # theirs stay idle
        if team.run is not None:
            binding = dict(team.run.binding)
            stages = max(stages, team.run.stages_done)
        state = ref.step(cmd)
        if binding and team.run is None:
            ends = [PlanEnd(e) for e in team.stats.endings]
            return binding, stages + team.stats.stages_done, ends[0] if ends else None
    return binding, stages, None


@pytest.mark.slow
@pytest.mark.parametrize("name", POOL.names)
def test_plan_maps_its_roles_and_advances(starts, name):
    assert starts[name], f"{name} was never active (six matches, hand-built starts)"
    plan = POOL.plans[POOL.index(name)]
    advanced = False
    for k, start in enumerate(starts[name]):
        binding, stages, end = _run_plan(name, start, seed=k)
        assert set(binding) == set(plan.role_names), f"{name}: roles not mapped"
        assert len(set(binding.values())) == len(binding)  # one player per role
        assert end is not None, f"{name} never ended from start {k}"
        if stages >= 1:
            advanced = True
            break
    assert advanced, f"{name}: no stage completed from {len(starts[name])} starts"
