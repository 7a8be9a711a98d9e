"""Each skill in a small scenario with a measurable outcome (real physics, seeded noise)."""

from collections.abc import Callable

import numpy as np
import pytest

from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.referee import Referee
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, Commands, PlayMode, WorldState
from psp_ros.skills import (
    TeamView,
    dribble,
    go_to,
    goalkeeper,
    intercept,
    mark_point,
    pass_to,
    shoot,
)
from psp_ros.teams.non_planning import ATTACKING, formation_targets

Controller = Callable[[TeamView, Commands], None]


@pytest.fixture
def cfg() -> SimConfig:
    return load_sim_config()


def _world(cfg: SimConfig, placements: dict[int, tuple[float, float]], ball, ball_vel=(0, 0),
           heading: dict[int, float] | None = None, seed: int = 0) -> Referee:
    """Everyone parked far up the pitch except the players placed for the scenario."""
    pos = np.column_stack([np.linspace(-45, 45, N_PLAYERS), np.full(N_PLAYERS, 33.0)])
    for i, p in placements.items():
        pos[i] = p
    h = np.zeros(N_PLAYERS)
    for i, a in (heading or {}).items():
        h[i] = a
    ref = Referee(cfg, np.random.default_rng(seed))
    ref.set_situation(PlayMode.PLAY_ON, pos, h, np.array(ball, float), np.array(ball_vel, float))
    return ref


def _drive(ref: Referee, control: Controller, cycles: int,
           stop: Callable[[WorldState], bool] | None = None) -> list[WorldState]:
    states = [ref.state()]
    for _ in range(cycles):
        view = TeamView.build(states[-1], ref.cfg)
        cmd = Commands.idle(N_PLAYERS)
        left = Commands.idle()
        control(view, left)
        cmd.kind[:N_PER_TEAM], cmd.power[:N_PER_TEAM] = left.kind, left.power
        cmd.direction[:N_PER_TEAM] = left.direction
        states.append(ref.step(cmd))
        if stop and stop(states[-1]):
            break
    return states


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("distance", [10.0, 20.0])
def test_pass_arrives_within_1_5_m_of_the_receiver(cfg, seed, distance):
    passer, receiver = 5, 8
    ref = _world(cfg, {passer: (0.0, 0.0), receiver: (distance, 8.0)}, ball=(0.6, 0.0),
                 seed=seed)
    kicked = []

    def control(view: TeamView, cmd: Commands) -> None:
        if not kicked and view.kickable[passer]:
            pass_to(view, passer, receiver, cmd, lead=0.0)
            kicked.append(True)
        elif kicked and view.state.ball_pos[0] > distance - 6.0:
            intercept(view, receiver, cmd)  # the receiver steps in only at the end

    states = _drive(ref, control, 60)
    assert kicked
    gaps = [np.hypot(*(s.ball_pos - s.pos[receiver])) for s in states]
    assert min(gaps) <= 1.5


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_shot_on_an_empty_goal_scores(cfg, seed):
    shooter = 9
    ref = _world(cfg, {shooter: (35.0, 6.0)}, ball=(35.7, 6.0), seed=seed)  # keeper parked

    def control(view: TeamView, cmd: Commands) -> None:
        if view.kickable[shooter]:
            shoot(view, shooter, cmd)
        else:
            intercept(view, shooter, cmd)

    states = _drive(ref, control, 40, stop=lambda s: s.play_mode is PlayMode.GOAL_LEFT)
    assert states[-1].score == (1, 0)


def test_intercept_reaches_a_crossing_ball(cfg):
    runner = 6
    ref = _world(cfg, {runner: (0.0, -10.0)}, ball=(-10.0, 0.0), ball_vel=(1.5, 0.0),
                 heading={runner: np.pi / 2})
    states = _drive(ref, lambda v, c: intercept(v, runner, c), 40,
                    stop=lambda s: np.hypot(*(s.ball_pos - s.pos[runner]))
                    <= cfg.physics.kickable_distance)
    assert np.hypot(*(states[-1].ball_pos - states[-1].pos[runner])) \
        <= cfg.physics.kickable_distance
    assert len(states) < 40


def test_dribble_carries_the_ball_to_the_target(cfg):
    runner, target = 7, np.array([25.0, 5.0])
    ref = _world(cfg, {runner: (0.0, 0.0)}, ball=(0.6, 0.0))

    def control(view: TeamView, cmd: Commands) -> None:
        if view.kickable[runner]:
            dribble(view, runner, target, cmd)
        else:
            intercept(view, runner, cmd)

    states = _drive(ref, control, 80)
    end = states[-1]
    assert np.hypot(*(end.ball_pos - target)) < 4.0
    # Under control all the way: the ball never got more than 5 m from the dribbler.
    assert max(np.hypot(*(s.ball_pos - s.pos[runner])) for s in states) < 5.0


def test_goalkeeper_stops_a_shot_at_the_goal_centre(cfg):
    keeper, shooter = 0, 9
    ref = _world(cfg, {keeper: (-51.0, 0.0), shooter: (-30.0, 1.0)}, ball=(-30.0, 0.0),
                 ball_vel=(-2.2, 0.0))

    def control(view: TeamView, cmd: Commands) -> None:
        spot = goalkeeper(view, keeper, cmd, clear_to=np.array([0.0, 30.0]))
        if spot is not None:
            go_to(view, np.array([keeper]), spot[None, :], cmd, tolerance=0.0)

    states = _drive(ref, control, 40)
    assert all(s.score == (0, 0) for s in states)
    assert states[-1].ball_owner == keeper


def test_formation_shifts_with_the_ball(cfg):
    ref = _world(cfg, {}, ball=(0.0, 0.0))
    centre = formation_targets(TeamView.build(ref.state(), cfg), ATTACKING)
    ref.physics.ball_pos[:] = (20.0, 10.0)
    shifted = formation_targets(TeamView.build(ref.state(), cfg), ATTACKING)
    moved = shifted[1:] - centre[1:]
    assert np.allclose(moved[:, 0], ATTACKING.shift_x * 20.0)
    assert (moved[:, 1] > 0).all()
    assert np.array_equal(shifted[0], centre[0])  # the keeper stays home


def test_marking_point_is_between_opponent_and_our_goal(cfg):
    ref = _world(cfg, {N_PER_TEAM + 8: (-20.0, 10.0)}, ball=(0.0, 0.0))
    view = TeamView.build(ref.state(), cfg)
    p = mark_point(view, N_PER_TEAM + 8, depth=2.0)
    goal = view.own_goal
    opp = np.array([-20.0, 10.0])
    assert np.hypot(*(p - opp)) == pytest.approx(2.0)
    assert np.hypot(*(goal - p)) < np.hypot(*(goal - opp))


def test_fastest_breaks_equal_reach_times_by_distance_not_index():
    cfg = load_sim_config()
    # Two players 2 m either side of a ball at rest: both reach it in the same whole
    # number of cycles; the one a little nearer must win whatever his index.
    for near, far in ((3, 7), (7, 3)):
        pos = np.zeros((N_PLAYERS, 2))
        pos[:, 0] = np.linspace(-50, 50, N_PLAYERS)
        pos[:, 1] = -34.0
        pos[near], pos[far] = (0.0, 2.0), (0.0, -2.05)
        heading = np.zeros(N_PLAYERS)
        heading[near], heading[far] = -np.pi / 2, np.pi / 2  # both facing the ball
        state = WorldState(0, PlayMode.PLAY_ON, (0, 0), np.zeros(2), np.zeros(2), pos,
                           np.zeros((N_PLAYERS, 2)), heading, -1)
        view = TeamView.build(state, cfg)
        assert view.reach_cycles[near] == view.reach_cycles[far]
        assert view.fastest(np.array([3, 7])) == near
