"""``psp-ros bag render`` (a bag to GIF and MP4, paced and cut) and the one-line errors of
``bag play`` and ``bag render`` that come before any graph is joined."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from bags import match_states, write_bag
from PIL import Image

from psp_ros.cli.main import main

CYCLES = 20


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("bags") / "match"
    write_bag(path, match_states(CYCLES))
    return path


def one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


def test_a_bag_renders_to_a_gif_of_one_frame_per_cycle(bag: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    import tqdm

    steps: list[int] = []
    update = tqdm.tqdm.update

    def counted(self, n=1):  # the bar's steps, whatever tqdm chose to draw of them
        steps.append(n)
        return update(self, n)

    monkeypatch.setattr(tqdm.tqdm, "update", counted)
    gif = tmp_path / "m.gif"
    assert main(["bag", "render", str(bag), "-o", str(gif)]) == 0
    out, err = capsys.readouterr()
    assert f"video: {gif} ({CYCLES + 1} frames at 10 fps, cycles 0..{CYCLES}" in out
    assert f"0/{CYCLES + 1}" in err  # the bar was shown, with the frame count
    assert sum(steps) == CYCLES + 1  # and ran to its end, a step a frame
    with Image.open(gif) as im:
        assert (im.n_frames, im.size) == (CYCLES + 1, (800, 540))
        assert im.info["duration"] == 100  # 10 frames a second


def test_from_to_and_speed_cut_and_pace_the_video(bag: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture) -> None:
    gif = tmp_path / "cut.gif"
    # Cycles 5..15 (0.5 s is cycle 5) at twice the match's pace: a frame every 2 cycles.
    assert main(["bag", "render", str(bag), "-o", str(gif), "--from", "0.5s", "--to", "15",
                 "--speed", "2"]) == 0
    assert "(6 frames at 10 fps, cycles 5..15, 0.5-1.5 s of the match at 2x)" in \
        capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.n_frames == 6


def test_a_bag_renders_to_an_mp4_with_ffmpeg(bag: Path, tmp_path: Path,
                                             capsys: pytest.CaptureFixture) -> None:
    if shutil.which("ffmpeg") is None:
        pytest.skip("no ffmpeg (scripts/system_tools.sh installs it): MP4 falls back to GIF")
    mp4 = tmp_path / "m.mp4"
    assert main(["bag", "render", str(bag), "-o", str(mp4), "--fps", "20"]) == 0
    # At 20 fps and the match's pace each cycle shows for two frames.
    assert f"video: {mp4} ({2 * CYCLES + 1} frames at 20 fps" in capsys.readouterr().out
    assert mp4.read_bytes()[4:8] == b"ftyp"
    if shutil.which("ffprobe") is None:
        pytest.skip("no ffprobe to count the MP4's frames (Debian's ffmpeg has it)")
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
                            "-show_entries", "stream=nb_read_frames,width,height,avg_frame_rate",
                            "-of", "json", str(mp4)], capture_output=True, text=True,
                           check=True, timeout=60)
    (stream,) = json.loads(probe.stdout)["streams"]
    assert (int(stream["nb_read_frames"]), stream["width"], stream["height"]) == (
        2 * CYCLES + 1, 800, 540)
    assert stream["avg_frame_rate"] == "20/1"


def test_without_ffmpeg_an_mp4_becomes_a_gif_beside_it(
        bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture,
        monkeypatch: pytest.MonkeyPatch) -> None:
    from psp_ros.sim import video

    monkeypatch.setattr(video, "ffmpeg_available", lambda: False)
    mp4 = tmp_path / "m.mp4"
    assert main(["bag", "render", str(bag), "-o", str(mp4), "--to", "5"]) == 0
    out, err = capsys.readouterr()
    gif = tmp_path / "m.gif"
    (note,) = [ln for ln in err.splitlines() if "note" in ln]
    assert note == (f"psp-ros bag render: note: no ffmpeg found to encode m.mp4 (apt install "
                    f"ffmpeg, or scripts/system_tools.sh): writing {gif} instead")
    assert not mp4.exists() and f"video: {gif} (6 frames" in out
    with Image.open(gif) as im:
        assert im.n_frames == 6


@pytest.mark.parametrize("verb", ["play", "render"])
def test_a_folder_that_is_not_a_bag_is_one_line_and_code_2(
        verb: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = ["-o", str(tmp_path / "v.gif")] if verb == "render" else []
    assert main(["bag", verb, str(tmp_path), *out]) == 2
    assert one_error(capsys.readouterr().err) == (
        f"psp-ros bag {verb}: error: {tmp_path} is not a rosbag2 folder (no metadata.yaml "
        f"in it)")
    (tmp_path / "metadata.yaml").write_text("not: a bag\n")
    assert main(["bag", verb, str(tmp_path), *out]) == 2
    assert "is damaged or unfinished" in one_error(capsys.readouterr().err)


def test_render_needs_world_states_in_the_span_and_a_video_name(
        bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    clock_only = tmp_path / "clock_only"
    write_bag(clock_only, match_states(3), world_state=False)
    assert main(["bag", "render", str(clock_only), "-o", str(tmp_path / "v.gif")]) == 1
    assert "no world state of a match in it" in one_error(capsys.readouterr().err)
    assert main(["bag", "render", str(bag), "-o", str(tmp_path / "v.gif"),
                 "--from", "100"]) == 1
    assert one_error(capsys.readouterr().err) == (
        f"psp-ros bag render: error: no world state from cycle 100 to the end in {bag} "
        f"(it has cycles 0..{CYCLES}, 0-2 s)")
    assert main(["bag", "render", str(bag), "-o", str(tmp_path / "v.avi")]) == 2
    assert "a video is .mp4 or .gif" in one_error(capsys.readouterr().err)
    with pytest.raises(SystemExit) as exc:
        main(["bag", "render", str(bag), "-o", str(tmp_path / "v.gif"), "--to", "soon"])
    assert exc.value.code == 2
    assert "expected a cycle (120) or a simulated time (12.5s)" in capsys.readouterr().err


def test_play_refuses_unknown_topics_a_namespace_it_cannot_move_and_an_empty_bag(
        bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["bag", "play", str(bag), "--topics", "world_state", "nope"]) == 2
    assert one_error(capsys.readouterr().err) == (
        f"psp-ros bag play: error: no topic nope in {bag} (it has /clock, /psp/world_state; "
        f"psp-ros bag info {bag} lists them all)")
    clock_only = tmp_path / "clock_only"
    write_bag(clock_only, match_states(3), world_state=False)
    assert main(["bag", "play", str(clock_only), "--namespace", "/replay"]) == 2
    assert "has no world state of a match" in one_error(capsys.readouterr().err)
    empty = tmp_path / "empty"
    write_bag(empty, [], empty_topics=("/psp/launcher/swap",))
    assert main(["bag", "play", str(empty)]) == 1
    assert one_error(capsys.readouterr().err) == (
        f"psp-ros bag play: error: nothing to play: {empty} holds no message")
