"""``Team.act_for``: a player's own row, computed alone, is bit for bit ``act``'s row.

A player node asks its copy of the team only for its own command (psp_ros.ros.brain).
The copies may skip work other players need, but nothing that changes what the team
does next: the 11 copies of a headless match, each asked only for its own row, must
command exactly what the one team commands, cycle after cycle, and their learners end
in the same state.
"""

from __future__ import annotations

import numpy as np
import pytest
from plans.plan_states import build_state

from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.referee import derive_streams
from psp_ros.sim.state import CommandKind, PlayMode, WorldState
from psp_ros.teams import make_team
from psp_ros.teams.base import Team
from psp_ros.teams.non_planning import ATTACKING, Style
from psp_ros.teams.opponents import OppA

CFG = load_sim_config()
SEED = 3
CYCLES = 1200


def copies(name: str) -> list[Team]:
    """Eleven copies of the home team, each seeded as Match seeds the home team."""
    return [make_team(name, CFG, derive_streams(SEED, 3)[1]) for _ in range(11)]


def same_bits(a: tuple[int, float, float], b: tuple[int, float, float]) -> bool:
    """Equal as commands bit for bit: the floats' bytes, so -0.0 and NaN count too."""
    return a[0] == b[0] and np.array(a[1:]).tobytes() == np.array(b[1:]).tobytes()


def run_state(team: Team) -> tuple | None:
    """A planning team's running plan as comparable values (None: none runs, or the
    team does not plan)."""
    run = getattr(team, "run", None)
    if run is None:
        return None
    actions = None if run.actions is None else [
        (a.kind, a.role, a.player, None if a.target is None else a.target.tobytes(),
         a.receiver, a.opponent) for a in run.actions]
    return (run.index, dict(run.binding), run.stage, run.stage_start, run.stages_done,
            actions, sorted(run.passed))


def play_row_by_row(home: str, away: str) -> tuple[Match, list[Team], list[str], int]:
    """A headless match in which 11 more copies of the home team each give only their
    own row every cycle. Returns the match, the copies, every row that differed from
    the match's home team, and how many of the home team's commands were kicks."""
    match = Match(home, away, CFG, SEED)
    mine = copies(home)
    differ: list[str] = []
    kicks = 0
    for _ in range(CYCLES):
        state = match.state
        rows = [team.act_for(state, i) for i, team in enumerate(mine)]
        match.step()  # the match's home team acts on the same state with act()
        full = match._cmd  # what the match sent the referee: the home team's first
        for i, row in enumerate(rows):
            want = (int(full.kind[i]), float(full.power[i]), float(full.direction[i]))
            if not same_bits(row, want):
                differ.append(f"cycle {state.cycle} player {i}: {row} != {want}")
        # A copy skips the other players' stage skills, but its run must move on as the
        # full team's does (a pass that left is gone in every copy).
        want_run = run_state(match.home)
        for i, team in enumerate(mine):
            if run_state(team) != want_run:
                differ.append(f"cycle {state.cycle} copy {i}: run {run_state(team)} != "
                              f"{want_run}")
        kicks += int(np.count_nonzero(full.kind[:11] == CommandKind.KICK))
    return match, mine, differ, kicks


@pytest.mark.parametrize(("home", "away"), [
    ("non-planning", "opp_a"), ("psp", "opp_a"), ("random-plans", "opp_b"),
    ("opp_a", "non-planning"), ("opp_b", "opp_a"),
])
def test_each_copy_gives_the_full_teams_row(home: str, away: str) -> None:
    match, mine, differ, kicks = play_row_by_row(home, away)
    assert not differ, f"{len(differ)} rows differ, first: {differ[:3]}"
    assert kicks > 20  # the ball handling ran, not only positioning
    want = match.home.rng.bit_generator.state
    assert all(team.rng.bit_generator.state == want for team in mine)
    if hasattr(match.home, "chooser"):
        assert match.home.chooser.decisions > 5
        digests = {team.chooser.state_digest() for team in mine}
        assert digests == {match.home.chooser.state_digest()}


def kick_off_in_formation(style: Style) -> WorldState:
    """Kick-off: OppA (ours, own frame) and the attacking team in formation, mirror
    symmetric about the long axis, so OppA's two forwards are level with equal room."""
    ours = np.array(style.formation)
    theirs = -np.array(ATTACKING.formation)
    pos = {i: (float(x), float(y)) for i, (x, y) in enumerate(np.vstack([ours, theirs]))}
    return build_state(pos, (0.0, 0.0), mode=PlayMode.KICK_OFF_RIGHT)


@pytest.mark.parametrize("pure", [False, True])
def test_a_team_whose_ball_handling_draws_skips_none_of_it(pure: bool) -> None:
    # OppA's clearance settles a tie between its forwards with a draw from its stream,
    # and its keeper works out where he would clear to every cycle. A copy asked for
    # another row that skipped the keeper would draw less than the team: its stream
    # would fall behind, and later draws differ. pure_ball_handling False keeps every
    # copy's stream with the team's; the test shows the flag is what does it.
    team = type("OppAVariant", (OppA,), {"pure_ball_handling": pure})
    state = kick_off_in_formation(OppA.style)
    full = team(CFG, np.random.default_rng(7))
    full.act(state)
    mine = [team(CFG, np.random.default_rng(7)) for _ in range(11)]
    for i, copy in enumerate(mine):
        copy.act_for(state, i)
    assert full.rng.bit_generator.state != np.random.default_rng(7).bit_generator.state
    in_step = [c.rng.bit_generator.state == full.rng.bit_generator.state for c in mine]
    assert all(in_step) is not pure


def test_copies_deciding_on_one_state_compute_the_active_plans_once() -> None:
    # The composed player nodes' copies decide on one shared state object: the second
    # copy reads the first one's active plans and features; another state (a copy of
    # the same one) gets them computed afresh, and equal.
    match = Match("psp", "opp_a", CFG, SEED)
    first, second = copies("psp")[:2]
    active: list = []
    while len(active) < 2:  # a state with a choice to make
        match.step()
        state = match.state
        active, feats = first._active_plans(state)
    again = second._active_plans(state)
    assert again[0] is active and again[1] is feats
    fresh = second._active_plans(state.copy())
    assert fresh[0] is not active
    assert fresh[0] == active and fresh[1].tobytes() == feats.tobytes()


def test_teams_with_other_plans_do_not_share_active_plans() -> None:
    # A pool narrowed with dataclasses.replace re-derives its identity from its plans
    # (PlanPool.__post_init__), so the shared answer is keyed on the plans themselves.
    from dataclasses import replace

    from psp_ros.config import config_dir
    from psp_ros.plans import load_pool
    from psp_ros.teams.planning import PSPTeam

    pool = load_pool(config_dir() / "plans/pool30")
    match = Match("psp", "opp_a", CFG, SEED)
    full = PSPTeam(CFG, derive_streams(SEED, 3)[1], pool=pool)
    active: list = []
    while len(active) < 2:
        match.step()
        active, _ = full._active_plans(match.state)
    k = active[0][0]
    one = PSPTeam(CFG, derive_streams(SEED, 3)[1], pool=replace(pool, plans=(pool.plans[k],)))
    got, feats = one._active_plans(match.state)
    assert [i for i, _ in got] == [0] and feats.shape == (1, 3)
