"""Pictures of the pitch (PNG) and short animations (GIF), with matplotlib. Never in the step."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib import animation, patches
from matplotlib.legend import Legend
from matplotlib.lines import Line2D

from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PER_TEAM, WorldState

LEFT_COLOUR, RIGHT_COLOUR = "#f2c500", "#1f6fd1"


def draw_pitch(ax: plt.Axes, pitch: Pitch) -> None:
    hl, hw = pitch.half_length, pitch.half_width
    ax.add_patch(patches.Rectangle((-hl - 4, -hw - 4), 2 * hl + 8, 2 * hw + 8, color="#3a8a3a"))
    line = {"color": "white", "lw": 1.2, "fill": False}
    ax.add_patch(patches.Rectangle((-hl, -hw), 2 * hl, 2 * hw, **line))
    ax.plot([0, 0], [-hw, hw], color="white", lw=1.2)
    ax.add_patch(patches.Circle((0, 0), pitch.centre_circle_radius, **line))
    for sx in (-1, 1):
        pa_w, ga_w = pitch.penalty_area_width / 2, pitch.goal_area_width / 2
        x0 = sx * hl
        ax.add_patch(patches.Rectangle((min(x0, x0 - sx * pitch.penalty_area_length), -pa_w),
                                       pitch.penalty_area_length, 2 * pa_w, **line))
        ax.add_patch(patches.Rectangle((min(x0, x0 - sx * pitch.goal_area_length), -ga_w),
                                       pitch.goal_area_length, 2 * ga_w, **line))
        ax.add_patch(patches.Rectangle((min(x0, x0 + sx * pitch.goal_depth),
                                        -pitch.goal_width / 2), pitch.goal_depth,
                                       pitch.goal_width, color="white", alpha=0.5))
    ax.set_xlim(-hl - 4, hl + 4)
    ax.set_ylim(-hw - 4, hw + 4)
    ax.set_aspect("equal")
    ax.axis("off")


def draw_legend(ax: plt.Axes, home: str, away: str) -> Legend:
    """Name each team beside its colour, in one row under the pitch: outside the axes, so
    it hides no part of the pitch (the left team is ``home``, the right ``away``)."""
    handles = [Line2D([], [], linestyle="none", marker="o", markersize=8, markerfacecolor=colour,
                      markeredgecolor="black", label=name)
               for name, colour in ((home, LEFT_COLOUR), (away, RIGHT_COLOUR))]
    return ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2,
                     frameon=False, fontsize=9, borderaxespad=0.3)


def draw_state(ax: plt.Axes, state: WorldState, title: str) -> list:
    """Draw ``state``'s players, numbers and ball on a pitch ``ax`` (draw_pitch), and
    ``title``; the artists drawn, for an animation to remove before the next frame."""
    artists = []
    for team, colour in ((slice(0, N_PER_TEAM), LEFT_COLOUR),
                         (slice(N_PER_TEAM, 2 * N_PER_TEAM), RIGHT_COLOUR)):
        pos = state.pos[team]
        artists.append(ax.scatter(pos[:, 0], pos[:, 1], s=60, c=colour, edgecolors="black",
                                  zorder=3))
        for k, (x, y) in enumerate(pos):
            artists.append(ax.text(x, y + 1.3, str(k + 1), fontsize=6, ha="center",
                                   color="white", zorder=4))
    artists.append(ax.scatter([state.ball_pos[0]], [state.ball_pos[1]], s=25, c="white",
                              edgecolors="black", zorder=5))
    artists.append(ax.set_title(title, fontsize=9))
    return artists


def frame_title(state: WorldState, home: str, away: str) -> str:
    """A frame's title: the score with the teams' names, the simulated time, play mode."""
    return (f"{home} {state.score[0]} - {state.score[1]} {away}   "
            f"t={state.sim_time:.1f} s   {state.play_mode.name.lower()}")


def render_png(state: WorldState, path: str | Path, pitch: Pitch, home: str = "left",
               away: str = "right") -> Path:
    """Save one picture of ``state`` with both formations and a legend of their colours."""
    fig, ax = plt.subplots(figsize=(10, 6.8))
    draw_pitch(ax, pitch)
    draw_legend(ax, home, away)
    draw_state(ax, state, frame_title(state, home, away))
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def render_gif(states: Sequence[WorldState], path: str | Path, pitch: Pitch, home: str = "left",
               away: str = "right", fps: int = 10, *,
               progress: Callable[[int], None] | None = None) -> Path:
    """Save an animation of ``states`` (one frame per state, a legend of the teams' colours
    throughout) as a GIF (Pillow writer). ``progress``, if given, is called once per frame,
    after drawing it, with the number of frames drawn so far (1 to ``len(states)``)."""
    if not states:
        raise ValueError("render_gif needs at least one state")
    fig, ax = plt.subplots(figsize=(8, 5.4))
    draw_pitch(ax, pitch)
    draw_legend(ax, home, away)
    drawn: list = []

    def frame(k: int) -> list:
        for a in drawn:
            if a is not ax.title:
                a.remove()
        drawn.clear()
        drawn.extend(draw_state(ax, states[k], frame_title(states[k], home, away)))
        return drawn

    anim = animation.FuncAnimation(fig, frame, frames=len(states), blit=False)
    path = Path(path)
    anim.save(path, writer=animation.PillowWriter(fps=fps),
              progress_callback=None if progress is None else lambda k, _n: progress(k + 1))
    plt.close(fig)
    return path
