"""Match pictures (render_png) and animations (render_gif): the legend of the teams'
colours, under the pitch; render_gif's progress callback, once per frame."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib import colors
from PIL import Image

from psp_ros.experiments.match import Match
from psp_ros.sim import render
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.render import LEFT_COLOUR, RIGHT_COLOUR, render_gif, render_png
from psp_ros.sim.state import WorldState

PITCH_GREEN = "#3a8a3a"  # draw_pitch's grass, 4 m beyond the lines


@pytest.fixture(scope="module")
def cfg() -> SimConfig:
    return load_sim_config()


@pytest.fixture(scope="module")
def states(cfg: SimConfig) -> list[WorldState]:
    match = Match("non-planning", "opp_a", cfg, seed=3)
    return [match.step() for _ in range(4)]


def _near(rgb: np.ndarray, colour: str, tol: int = 12) -> np.ndarray:
    """Pixels within ``tol`` per channel of ``colour`` (a GIF's palette shifts them a bit)."""
    target = np.array(colors.to_rgb(colour)) * 255.0
    return np.all(np.abs(rgb.astype(float) - target) <= tol, axis=-1)


def _below_the_pitch(rgb: np.ndarray) -> np.ndarray:
    """The rows under the grass: where the legend is drawn, outside the pitch."""
    rows = np.flatnonzero(_near(rgb, PITCH_GREEN, tol=3).any(axis=1))
    assert rows.size, "no pitch in the picture"
    return rgb[rows[-1] + 1:]


def _assert_legend_pixels(rgb: np.ndarray) -> None:
    strip = _below_the_pitch(rgb)
    left, right = _near(strip, LEFT_COLOUR), _near(strip, RIGHT_COLOUR)
    assert left.sum() > 20 and right.sum() > 20, (left.sum(), right.sum())
    # One row, the home team first (left of the away team's marker).
    assert np.flatnonzero(left.any(axis=0)).max() < np.flatnonzero(right.any(axis=0)).min()


def test_png_legend_names_each_team_by_its_colour(cfg, states, tmp_path, monkeypatch):
    figures: list[plt.Figure] = []
    extents: list = []  # the legend's box, then the pitch axes', as saved
    close = plt.close

    def keep(fig: plt.Figure) -> None:
        figures.append(fig)
        renderer = fig.canvas.get_renderer()
        extents.extend(a.get_window_extent(renderer) for a in (fig.axes[0].get_legend(),
                                                               fig.axes[0]))
        close(fig)

    monkeypatch.setattr(render.plt, "close", keep)
    path = render_png(states[-1], tmp_path / "end.png", cfg.pitch, home="psp", away="opp_b")
    (fig,) = figures
    legend = fig.axes[0].get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["psp", "opp_b"]
    faces = [colors.to_hex(h.get_markerfacecolor()) for h in legend.legend_handles]
    assert faces == [LEFT_COLOUR, RIGHT_COLOUR]
    # Outside the pitch: the legend's box lies under the axes that hold the pitch.
    box, pitch = extents
    assert box.y1 <= pitch.y0
    rgb = np.asarray(Image.open(path).convert("RGB"))
    _assert_legend_pixels(rgb)


def test_gif_frames_carry_the_legend(cfg, states, tmp_path):
    path = render_gif(states, tmp_path / "r.gif", cfg.pitch, "psp", "opp_a")
    with Image.open(path) as gif:
        assert gif.n_frames == len(states)
        for k in (0, gif.n_frames - 1):
            gif.seek(k)
            _assert_legend_pixels(np.asarray(gif.convert("RGB")))


def test_gif_progress_is_called_once_per_frame(cfg, states, tmp_path):
    done: list[int] = []
    render_gif(states, tmp_path / "r.gif", cfg.pitch, fps=5, progress=done.append)
    assert done == list(range(1, len(states) + 1))


def test_gif_without_progress_keeps_the_old_call(cfg, states, tmp_path):
    path = render_gif(states[:1], str(tmp_path / "one.gif"), cfg.pitch, "left", "right", 10)
    assert isinstance(path, Path) and path.read_bytes()[:3] == b"GIF"
