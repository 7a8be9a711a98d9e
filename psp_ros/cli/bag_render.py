"""``psp-ros bag render BAG_DIR -o match.mp4|.gif``: a recording drawn as a video.

The bag's world states (the topic ``NS/world_state`` of its match) are decoded
(psp_ros.ros.codec), one state per cycle (the referee republishes cycle 0 until
kick-off: the first copy is kept), cut to ``--from``/``--to`` (cycles, or simulated
times such as ``12.5s``) and paced to ``--fps`` frames a second at ``--speed`` times
the match's speed (psp_ros.sim.video). Without ffmpeg an MP4 becomes a GIF beside it.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from psp_ros.args import given_path, positive_float


@dataclass(frozen=True)
class Bound:
    """A ``--from``/``--to`` value: a cycle, or a simulated time in seconds."""

    cycle: int | None = None
    seconds: float | None = None

    def at_or_after(self, state: Any) -> bool:
        return state.cycle >= self.cycle if self.cycle is not None \
            else state.sim_time >= self.seconds - 1e-9

    def at_or_before(self, state: Any) -> bool:
        return state.cycle <= self.cycle if self.cycle is not None \
            else state.sim_time <= self.seconds + 1e-9

    def __str__(self) -> str:
        return f"cycle {self.cycle}" if self.cycle is not None else f"{self.seconds:g} s"


def bound(text: str) -> Bound:
    """argparse type of ``--from``/``--to``: ``120`` (a cycle) or ``12.5s`` (seconds of
    simulated time)."""
    import math

    t = text.strip().lower()
    try:
        if t.endswith("s"):
            seconds = float(t[:-1])
            if math.isfinite(seconds) and seconds >= 0:
                return Bound(seconds=seconds)
        elif int(t) >= 0:
            return Bound(cycle=int(t))
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(
        f"expected a cycle (120) or a simulated time (12.5s), >= 0, got {text!r}")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", metavar="BAG_DIR", help="a rosbag2 folder with a match's world states")
    p.add_argument("-o", "--output", type=given_path, required=True, metavar="VIDEO",
                   help="the video: .mp4 (ffmpeg; without it a .gif beside it, with a "
                        "note) or .gif")
    p.add_argument("--from", dest="start", type=bound, default=None, metavar="WHEN",
                   help="from this cycle (120) or simulated time (12.5s) on (default: "
                        "the first world state)")
    p.add_argument("--to", dest="end", type=bound, default=None, metavar="WHEN",
                   help="up to this cycle or simulated time (default: the last)")
    p.add_argument("--fps", type=positive_float, default=10.0,
                   help="frames per second of the video (default 10)")
    p.add_argument("--speed", type=positive_float, default=1.0,
                   help="simulated seconds per second of video (default 1: the match's "
                        "pace; 4 is four times as fast)")
    p.add_argument("--home", default="left", help="the left team's name in the title")
    p.add_argument("--away", default="right", help="the right team's name in the title")


def _fail(text: str, code: int) -> int:
    print(f"psp-ros bag render: error: {text}", file=sys.stderr)
    return code


def world_states(reader: Any) -> tuple[list[Any], int] | str:
    """The bag's world states, one per cycle in the order of cycles, and how many
    messages did not decode; or why there are none."""
    from psp_ros.ros.codec import world_state_from_serialized
    from psp_ros.ros.playback import WORLD_STATE_TYPE, match_namespace
    from psp_ros.ros.topics import WORLD_STATE, qualified

    ns = match_namespace(reader.connections)
    if ns is None:
        kinds = sorted({c.msgtype for c in reader.connections})
        return (f"no world state of a match in it ({WORLD_STATE_TYPE} on NS/{WORLD_STATE}; "
                f"it has {', '.join(kinds) or 'no topic'}): nothing to draw")
    conns = [c for c in reader.connections if c.topic == qualified(WORLD_STATE, ns)]
    by_cycle: dict[int, Any] = {}
    bad = 0
    for _, _, raw in reader.messages(connections=conns):
        try:
            state = world_state_from_serialized(bytes(raw))
        except ValueError:
            bad += 1
            continue
        by_cycle.setdefault(state.cycle, state)
    if not by_cycle:
        return f"its topic {conns[0].topic} holds no world state" + \
            (f" that decodes ({bad} do not)" if bad else "")
    return [by_cycle[c] for c in sorted(by_cycle)], bad


def main(args: argparse.Namespace) -> int:
    from psp_ros.cli.bag import BagError, open_bag
    from psp_ros.sim.video import VIDEO_SUFFIXES, ffmpeg_available

    out: Path = args.output
    if out.suffix.lower() not in VIDEO_SUFFIXES:
        return _fail(f"-o {out}: a video is .mp4 or .gif", 2)
    if not out.parent.is_dir():
        return _fail(f"no folder {str(out.parent)!r} to write {out.name} in", 2)
    try:
        reader = open_bag(Path(args.bag))
    except BagError as exc:
        return _fail(str(exc), 2)
    try:
        found = world_states(reader)
    finally:
        reader.close()
    if isinstance(found, str):
        return _fail(f"{args.bag}: {found}", 1)
    states, bad = found
    if bad:
        print(f"psp-ros bag render: warning: {bad} world states of {args.bag} do not "
              f"decode; left out", file=sys.stderr)
    chosen = [s for s in states
              if (args.start is None or args.start.at_or_after(s))
              and (args.end is None or args.end.at_or_before(s))]
    if not chosen:
        span = f"cycles {states[0].cycle}..{states[-1].cycle}, " \
               f"{states[0].sim_time:g}-{states[-1].sim_time:g} s"
        return _fail(f"no world state from {args.start or 'the start'} to "
                     f"{args.end or 'the end'} in {args.bag} (it has {span})", 1)
    if out.suffix.lower() == ".mp4" and not ffmpeg_available():
        gif = out.with_suffix(".gif")
        print(f"psp-ros bag render: note: no ffmpeg found to encode {out.name} (apt "
              f"install ffmpeg, or scripts/system_tools.sh): writing {gif} instead",
              file=sys.stderr)
        out = gif
    return _render(chosen, out, args)


def _render(states: list[Any], out: Path, args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from psp_ros.sim.config import load_sim_config
    from psp_ros.sim.video import paced, render_video

    frames = paced(states, args.fps, args.speed)
    pitch = load_sim_config().pitch
    with tqdm(total=len(frames), unit="frame", desc=f"rendering {out.name}",
              file=sys.stderr, leave=False) as bar:
        render_video(frames, out, pitch, args.home, args.away, args.fps,
                     on_frame=lambda _k: bar.update())
    first, last = states[0], states[-1]
    print(f"video: {out} ({len(frames)} frames at {args.fps:g} fps, cycles {first.cycle}.."
          f"{last.cycle}, {first.sim_time:g}-{last.sim_time:g} s of the match at "
          f"{args.speed:g}x)", flush=True)
    return 0
