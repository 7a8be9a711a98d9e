"""The monitor's feeds and frames without a browser or a graph: a recording plays,
pauses, seeks and changes speed as the page asks; what it draws is the world state;
bad requests from a page are ignored."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from bags import match_states, write_bag

from psp_ros.monitor.frames import RateMeter, state_record
from psp_ros.monitor.recording import NotARecording, NoWorldStates, RecordingFeed


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    states = match_states(300)
    path = tmp_path_factory.mktemp("rec") / "bag"
    write_bag(path, states)
    return path, states


def test_a_frame_is_the_world_state_as_drawn(recording) -> None:
    _, states = recording
    s = states[123]
    rec = state_record(s)
    assert rec["cycle"] == 123 and rec["time"] == 12.3 and rec["play_mode"] == s.play_mode.name
    assert rec["score"] == list(s.score)
    assert rec["ball"] == [round(float(v), 3) for v in s.ball_pos]
    assert [p[:2] for p in rec["players"]] == [[0, u] for u in range(1, 12)] + \
        [[1, u] for u in range(1, 12)]
    assert rec["players"][13][2:4] == [round(float(v), 3) for v in s.pos[13]]
    json.dumps(rec)  # what the page gets


def test_a_recording_plays_pauses_seeks_and_changes_speed(recording, monkeypatch) -> None:
    path, states = recording
    clock = [100.0]
    monkeypatch.setattr("psp_ros.monitor.recording.time.monotonic", lambda: clock[0])
    feed = RecordingFeed(path)
    assert (feed.cycles[0], feed.cycles[-1]) == (0, 300)
    first = feed.snapshot()
    assert first["state"] == "playing" and first["world"]["cycle"] == 0
    clock[0] += 2.0  # two seconds at 1x: 20 cycles on
    assert feed.snapshot()["world"]["cycle"] == 20
    feed.control({"cmd": "pause"})
    clock[0] += 5.0
    paused = feed.snapshot()
    assert paused["state"] == "paused" and paused["world"]["cycle"] == 20
    feed.control({"cmd": "seek", "cycle": 250})
    seek = feed.snapshot()
    assert seek["world"] == state_record(states[250])
    feed.control({"cmd": "speed", "value": 7})  # the nearest offered speed
    assert feed.speed == 5.0
    feed.control({"cmd": "play"})
    clock[0] += 0.5  # 25 cycles at 5x
    assert feed.snapshot()["world"]["cycle"] == 275
    clock[0] += 60.0
    end = feed.snapshot()
    assert end["state"] == "over" and end["world"]["cycle"] == 300
    assert end["recording"]["playing"] is False
    feed.control({"cmd": "play"})  # at the end: from the start again
    assert feed.snapshot()["world"]["cycle"] == 0
    for junk in ({"cmd": "seek", "cycle": "x"}, {"cmd": "speed", "value": float("nan")},
                 {"cmd": "rm -rf"}, {}):
        feed.control(junk)  # a page is not trusted: ignored
    assert feed.speed == 5.0


def test_a_folder_that_is_no_bag_or_holds_no_world_state_is_one_line(tmp_path) -> None:
    with pytest.raises(NotARecording, match=r"is not a rosbag2 folder \(no such folder\)"):
        RecordingFeed(tmp_path / "nothing")
    path = tmp_path / "clock_only"
    write_bag(path, match_states(5), world_state=False)
    with pytest.raises(NoWorldStates, match=r"has no psp_ros_msgs/msg/WorldState topic "
                                            r"\(its topics: /clock\)"):
        RecordingFeed(path)


def test_the_rate_is_cycles_per_wall_second_and_restarts_with_a_new_match() -> None:
    meter = RateMeter(window=2.0)
    for k in range(11):
        meter.add(10.0 + 0.1 * k, 100 + 30 * k)  # 300 cycles/s
    assert meter.rate(11.0) == pytest.approx(300.0)
    meter.add(11.1, 0)  # a new match began
    assert meter.rate(11.1) == 0.0
    assert meter.rate(20.0) == 0.0  # nothing heard for longer than the window
