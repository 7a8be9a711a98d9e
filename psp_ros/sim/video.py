"""Videos of a match (MP4 with ffmpeg, or GIF), frame by frame, with the picture of
``render_gif`` (psp_ros.sim.render: the pitch, the legend, the players and the ball,
the title): what ``psp-ros bag render`` draws. Never in the step.

``paced`` picks the state each frame shows, so that a video of ``fps`` frames a second
runs ``speed`` times as fast as the match; ``render_video`` draws them and reports each
frame drawn (a progress bar's hook).
"""

from __future__ import annotations

import bisect
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import WorldState

VIDEO_SUFFIXES = (".mp4", ".gif")
FIGSIZE = (8, 5.4)  # render_gif's
DPI = 100  # 800 x 540 pixels: even sides, as H.264 needs


def paced(states: Sequence[WorldState], fps: float, speed: float) -> list[WorldState]:
    """The state each frame shows: frame k the newest state at or before simulated time
    ``first + k * speed / fps``, up to the last state (a state is repeated when frames
    come faster than cycles, skipped when slower). ``states`` in the order of time."""
    if not states:
        raise ValueError("a video needs at least one state")
    if not (fps > 0 and speed > 0):
        raise ValueError(f"fps and speed are > 0, got {fps} and {speed}")
    times = [s.sim_time for s in states]
    step = speed / fps
    count = int((times[-1] - times[0]) / step + 1e-9) + 1
    return [states[bisect.bisect_right(times, times[0] + k * step + 1e-9) - 1]
            for k in range(count)]


def ffmpeg_available() -> bool:
    """Whether matplotlib finds ffmpeg (``animation.ffmpeg_path``, else on PATH)."""
    from matplotlib import animation

    return animation.FFMpegWriter.isAvailable() or shutil.which("ffmpeg") is not None


def render_video(frames: Sequence[WorldState], path: str | Path, pitch: Pitch,
                 home: str = "left", away: str = "right", fps: float = 10.0,
                 on_frame: Callable[[int], None] | None = None) -> Path:
    """Save ``frames`` (one state a frame) as an MP4 (ffmpeg, H.264) or a GIF (Pillow),
    by ``path``'s suffix, at ``fps`` frames a second; ``on_frame(k)`` after frame k."""
    import matplotlib.pyplot as plt
    from matplotlib import animation

    from psp_ros.sim.render import draw_legend, draw_pitch, draw_state, frame_title

    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise ValueError(f"a video is {' or '.join(VIDEO_SUFFIXES)}, not {path.name!r}")
    if not frames:
        raise ValueError("a video needs at least one frame")
    if path.suffix.lower() == ".mp4":
        writer: animation.AbstractMovieWriter = animation.FFMpegWriter(
            fps=fps, codec="h264", extra_args=["-pix_fmt", "yuv420p"])
    else:
        writer = animation.PillowWriter(fps=fps)
    fig, ax = plt.subplots(figsize=FIGSIZE)
    try:
        draw_pitch(ax, pitch)
        draw_legend(ax, home, away)
        drawn: list = []
        with writer.saving(fig, str(path), DPI):
            for k, state in enumerate(frames):
                for a in drawn:
                    if a is not ax.title:
                        a.remove()
                drawn = draw_state(ax, state, frame_title(state, home, away))
                writer.grab_frame()
                if on_frame is not None:
                    on_frame(k)
    finally:
        plt.close(fig)
    return path
