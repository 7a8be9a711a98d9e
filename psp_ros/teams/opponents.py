"""The opponents. OppA defends from the sides, OppB defends the centre.

Both play the same skills as the baseline; what differs is where they defend: OppA
keeps its back line and midfield wide and presses hard on the wings, leaving the
centre channel thin and slack, so passes through the centre pay against it; OppB packs
the centre, presses hard there and lets the wings be, so attacks down the wings pay.
When they win the ball they clear it long instead of building up.
"""

from __future__ import annotations

import numpy as np

from psp_ros.sim.state import N_PER_TEAM, Commands
from psp_ros.skills import TeamView, kick_to
from psp_ros.teams.base import register
from psp_ros.teams.non_planning import SkillTeam, Style


class DefensiveTeam(SkillTeam):
    """A team that holds a defensive shape, presses only near its shape, and clears long."""

    pure_ball_handling = False  # clear_target settles ties with a draw from the stream

    def handle_ball(self, view: TeamView, i: int, cmd: Commands) -> None:
        kick_to(view, i, self.clear_target(view), 1.0, cmd)

    def clear_target(self, view: TeamView) -> np.ndarray:
        s = view.state
        # Long ball toward the most advanced forward; between forwards level with each
        # other (at every kick-off), the one with more room, and if that is a tie too,
        # a draw from the team's own stream: an index rule sent every kick-off, and so
        # the play after each of our goals, down the same wing.
        fwd = s.pos[8:N_PER_TEAM]
        level = (fwd[:, 0] >= fwd[:, 0].max() - 1.0).nonzero()[0]
        if level.size > 1:
            d = s.pos[None, N_PER_TEAM:] - fwd[level][:, None]  # (level, 11, 2)
            room = np.hypot(d[..., 0], d[..., 1]).min(axis=1)  # nearest opponent's distance
            level = level[room >= room.max() - 1e-6]
        j = int(level[0] if level.size == 1 else level[self.rng.integers(level.size)])
        return fwd[j] + np.array([4.0, 0.0])


@register("opp_a")
class OppA(DefensiveTeam):
    """Defends from the sides: wide and hard on the wings, thin in the centre.

    The full backs and the wide midfielders stand 18-28 m off the pitch's long axis
    (y = 0) and press hard and fast on the wings: whoever is first to a ball out there
    goes for it, however far (press_cycles 40, beyond the 32 cycles of the reach
    prediction; chase_power 90). The centre has only the two centre backs, 9 m off the
    axis, and they step out only briefly (press_cycles_centre 4). Like OppB, the block
    holds a line at the edge of its penalty area (``deepest`` -40). So wing attacks lose
    the ball, and the centre is where plans pay: over whole matches, plans kept to the
    middle score more than the individual skills' dribble at goal, which runs into a
    centre back (docs/experiments.md, "Teams").

    An earlier shape left the centre empty (nobody within 15 m of the axis, no press
    there, no line) and pressed the wings softly (20 cycles, power 60). It conceded to
    almost any attack: nearly every plan led to a goal, and a dribble straight at goal
    scored as often as the best plans, so no plan choice could beat the individual
    skills.

    The shape that followed pressed its wings 30 cycles and its centre 8. Over 2-h matches
    (seeds 11-12) a fixed centre theta scored only 1.16 times the better of individual
    skills and a uniform choice of plans (3.74 against 3.23 and 3.20), while one hour
    of one policy moves by about 0.15 goals per 100 s: PSP's last hour could not be told
    apart from the baselines' with five seeds, however well it learned. With 40 and 4 it
    is 1.19 times (4.01 against 3.31 and 3.38), and the uniform choice stays level with
    individual skills (docs/experiments.md, "Teams").
    """

    style = Style(
        formation=(
            (-50.0, 0.0), (-38.0, 25.0), (-40.0, 9.0), (-40.0, -9.0), (-38.0, -25.0),
            (-26.0, 28.0), (-24.0, 18.0), (-24.0, -18.0), (-26.0, -28.0),
            (-8.0, 24.0), (-8.0, -24.0),
        ),
        shift_x=0.3, shift_y=0.05, press_cycles=40, press_cycles_centre=4,
        press_own_half=False, move_power=60.0, chase_power=90.0, deepest=-40.0,
    )


@register("opp_b")
class OppB(DefensiveTeam):
    """Defends the centre: a compact block around the middle channel, open wings.

    Everyone but the forwards stands within 9 m of the pitch's long axis (y = 0), and the
    block holds a line at the edge of its penalty area (``deepest`` -40: no field
    player goes deeper, not even for the ball). In the centre channel it presses hard
    and fast (press_cycles_centre 30, chase_power 90); on the wings it hardly presses
    (press_cycles 4). So an attack through the middle runs into the block and loses the
    ball, while one down a wing gets behind the line, where only the keeper is.

    Its centre channel is as wide as the block (``centre_half_width`` 14: 9 m plus the
    0.15 x ball_y shift, 5 m with the ball on a touchline). With the default 10 m the
    block's wide players stood 10-14 m out yet pressed like wingers, so a team in the
    inside channels was let be: there the choice of plan hardly mattered, and over
    3-h matches the best fixed theta scored only 1.3 times the uniform choice (1.9 vs
    1.47 goals per 100 s), too little for the choice to be worth learning much. With
    the channel as wide as the block, the wing attacks score 1.4 times the uniform
    choice (docs/experiments.md, "Teams").

    An earlier shape held no line, so as the ball came near its formation (shifted
    0.3 x ball_x) dropped onto the goal line and stood across the whole goal mouth, and
    it pressed the centre less (15 cycles, power 66). Against it the wing attacks ended
    in shots into that wall, and no fixed theta scored more than a uniform choice.
    """

    style = Style(
        formation=(
            (-50.0, 0.0), (-40.0, 7.0), (-42.0, 2.5), (-42.0, -2.5), (-40.0, -7.0),
            (-30.0, 9.0), (-32.0, 0.0), (-30.0, -9.0), (-22.0, 4.0),
            (-6.0, 6.0), (-6.0, -6.0),
        ),
        shift_x=0.3, shift_y=0.15, press_cycles=4, centre_half_width=14.0,
        press_cycles_centre=30, press_own_half=False, move_power=60.0, chase_power=90.0,
        deepest=-40.0,
    )
