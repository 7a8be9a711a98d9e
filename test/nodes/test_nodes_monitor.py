"""``psp-ros monitor`` in a real (headless) chromium: a live match, then its recording.

What is checked is read from the rendered page (on-screen boxes of the SVG elements,
the texts shown), not from the page's source: the players and the ball are drawn where
the recorded world state of the cycle on screen puts them, the cycle and score advance,
the page says when the match is over and follows the next match that starts, a browser
that goes away mid-stream changes nothing, and a recording plays, pauses and seeks.
"""

from __future__ import annotations

import re
import shutil
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from browser import READ_PAGE, Browser, on_screen
from nodes_harness import LEARNING, python_module, wait_for
from rosbags.rosbag2 import Reader

from psp_ros.ros.codec import world_state_from_serialized
from psp_ros.sim.geometry import Pitch

pytestmark = [pytest.mark.ros, pytest.mark.system,
              pytest.mark.skipif(shutil.which("chromium") is None,
                                 reason="chromium is not installed (scripts/system_tools.sh)")]
PITCH = Pitch()
TOLERANCE_PX = 2.5  # a drawn centre this close to where the state puts it


def url_of(proc: Any) -> str:
    m = re.search(r"monitor: (http://\S+)", proc.output())
    return m.group(1) if m else ""


def recorded_states(bag: Path) -> dict[int, Any]:
    with Reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic == "/psp/world_state"]
        states = [world_state_from_serialized(bytes(raw))
                  for _, _, raw in reader.messages(connections=conns)]
    return {s.cycle: s for s in states}


def check_drawn(page: dict[str, Any], state: Any) -> None:
    """Every player and the ball on screen where ``state`` puts them."""
    assert len(page["players"]) == 22
    for i in range(22):
        side, unum = (0, i + 1) if i < 11 else (1, i - 10)
        x, y = on_screen(page, *state.pos[i], PITCH.length, PITCH.width)
        cx, cy = page["players"][f"p{side}_{unum}"][:2]
        assert abs(cx - x) <= TOLERANCE_PX and abs(cy - y) <= TOLERANCE_PX, \
            (f"cycle {state.cycle}: player {side}/{unum} drawn at ({cx:.1f}, {cy:.1f}), "
             f"the state puts it at ({x:.1f}, {y:.1f})")
    bx, by = on_screen(page, *state.ball_pos, PITCH.length, PITCH.width)
    assert abs(page["ball"][0] - bx) <= TOLERANCE_PX and abs(page["ball"][1] - by) \
        <= TOLERANCE_PX, f"cycle {state.cycle}: the ball is drawn elsewhere"
    assert page["score"] == list(state.score)


def test_the_monitor_follows_a_live_match_and_plays_its_recording(
        launch: Callable, spawn: Callable, tmp_path: Path) -> None:
    monitor = spawn("monitor", python_module("psp_ros.cli.main", "monitor", "--port", "0"))
    wait_for(lambda: url_of(monitor), 60, what="the monitor's URL")
    url = url_of(monitor)
    samples: list[dict[str, Any]] = []
    with Browser(url) as page:
        wait_for(lambda: page.evaluate(READ_PAGE)["state"] == "waiting", 60,
                 what="the page waiting for a match")
        match, run_dir = launch("match", home="psp", away="opp_a", seed=1, max_cycles=2500,
                                players_per_process=11, record=True, learning=LEARNING)
        wait_for(lambda: page.evaluate(READ_PAGE)["cycle"] > 0, 120, what="a cycle drawn")
        for _ in range(4):  # the cycle advances on screen while the match runs
            seen = samples[-1]["cycle"] if samples else 0
            wait_for(lambda s=seen: page.evaluate(READ_PAGE)["cycle"] > s, 60,
                     what="the cycle on screen to advance")
            samples.append(page.evaluate(READ_PAGE))
        assert match.wait(timeout=300) == 0, match.output()[-3000:]
        over = wait_for(lambda: (p := page.evaluate(READ_PAGE))["state"] == "over" and p,
                        60, what="the page saying the match is over")
        assert over["stateText"] == "match over" and over["cycle"] >= 2499
        assert over["plan"] != "-" and "agree" in over["agree"]  # the learners were shown
    # A browser that went away changed nothing: the monitor serves the next one, which
    # follows the next match.
    assert monitor.proc.poll() is None, monitor.output()[-2000:]
    with Browser(url) as page:
        wait_for(lambda: page.evaluate(READ_PAGE)["state"] == "over", 60,
                 what="a new page showing the last match's end")
        # No cycle limit: a short match can be over before discovery has matched the
        # monitor with the new referee. It is stopped once the page follows it.
        second, _ = launch("second", seed=2, max_cycles=0, players_per_process=11)
        followed = wait_for(lambda: (p := page.evaluate(READ_PAGE))["state"] == "playing"
                            and p["cycle"] > 0, 120, raise_on_timeout=False)
        assert followed, (f"the page did not follow the next match: it shows "
                          f"{page.evaluate(READ_PAGE)['stateText']!r}; the launcher said: "
                          f"{second.output()[-2000:]}")
        second.proc.send_signal(signal.SIGINT)
        assert second.wait(timeout=60) == 128 + signal.SIGINT, second.output()[-3000:]
    assert "Traceback" not in monitor.output()

    states = recorded_states(run_dir / "bag")
    assert [s["cycle"] for s in samples] == sorted(s["cycle"] for s in samples)
    for sample in samples:
        check_drawn(sample, states[sample["cycle"]])
    check_drawn(over, states[over["cycle"]])

    player = spawn("replay", python_module("psp_ros.cli.main", "monitor",
                                           str(run_dir / "bag"), "--port", "0"))
    wait_for(lambda: url_of(player), 60, what="the recording's URL")
    with Browser(url_of(player)) as page:
        wait_for(lambda: page.evaluate(READ_PAGE)["state"] == "playing", 60,
                 what="the recording playing")
        page.evaluate("document.getElementById('play').click()")
        wait_for(lambda: page.evaluate(READ_PAGE)["state"] == "paused", 30, what="pause")
        page.evaluate("(() => { const s = document.getElementById('seek'); s.value = 1234; "
                      "s.dispatchEvent(new Event('input')); "
                      "s.dispatchEvent(new Event('change')); })()")
        seek = wait_for(lambda: (p := page.evaluate(READ_PAGE))["cycle"] == 1234 and p, 30,
                        what="the seek to cycle 1234")
        check_drawn(seek, states[1234])
        page.evaluate("(() => { const s = document.getElementById('speed'); s.value = '50'; "
                      "s.dispatchEvent(new Event('change')); "
                      "document.getElementById('play').click(); })()")
        end = wait_for(lambda: (p := page.evaluate(READ_PAGE))["state"] == "over" and p, 120,
                       what="the recording played to its end at 50x")
        check_drawn(end, states[end["cycle"]])
        assert end["cycle"] == max(states)


def test_bad_input_is_one_line(spawn: Callable, tmp_path: Path) -> None:
    import socket
    import subprocess

    def run(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(python_module("psp_ros.cli.main", "monitor", *args),
                              capture_output=True, text=True, timeout=60)

    not_a_bag = run(str(tmp_path))
    assert not_a_bag.returncode == 2
    assert not_a_bag.stderr.strip() == (f"psp-ros monitor: error: {tmp_path} is not a rosbag2 "
                                        f"folder (no metadata.yaml in it)")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        in_use = run("--port", str(port))
    assert in_use.returncode == 2, in_use.stderr
    assert in_use.stderr.strip() == (f"psp-ros monitor: error: port {port} is in use on "
                                     f"127.0.0.1: give another with --port (0: any free one)")
