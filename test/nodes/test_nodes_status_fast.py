"""Agreement of the players' statuses, the team status table, the goal-rate windows: no ROS."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from psp_ros.cli.team import format_table
from psp_ros.config import ConfigError
from psp_ros.launch.config import load_match_config
from psp_ros.launch.report import goal_rate_windows, plot_goal_rate, swap_cycles
from psp_ros.ros.status import (
    Agreement,
    PlayerStatus,
    StatusBoard,
    final_status_path,
    read_final_statuses,
    write_final_status,
)


def status(unum: int, index: int, digest: str = "d" * 64, theta=(0.5, -0.25, 0.0)
           ) -> PlayerStatus:
    return PlayerStatus(unum=unum, decision_index=index, plan_id=3, plan_name="centre_3",
                        stage=1, theta=tuple(theta), digest=digest, cycle=10 * index)


def test_all_agree() -> None:
    a = Agreement(tuple(range(1, 12)), {u: status(u, 7) for u in range(1, 12)})
    assert a.agree and a.decision_index == 7
    assert a.text() == "11/11 players agree at decision 7: digest dddddddddddd"
    assert a.brief() == "agree 11/11 @7"
    assert a.theta() == [0.5, -0.25, 0.0]


def test_one_differs_and_one_is_missing() -> None:
    statuses = {u: status(u, 7) for u in range(1, 11)}
    statuses[4] = status(4, 7, digest="e" * 64)
    a = Agreement(tuple(range(1, 12)), statuses)
    assert not a.agree and a.differ == (4,) and a.missing == (11,)
    assert a.text() == ("players differ: 4 (decision 7, digest eeeeeeeeeeee); no status from "
                        "players 11; 9/11 agree at decision 7: digest dddddddddddd")
    assert a.brief() == "DIFFER [4,11] @7"
    table = format_table(statuses, a)
    assert "eeeeeeeeeeee *" in table and "(no status)" in table


def test_board_snapshot_is_the_latest_common_decision() -> None:
    board = StatusBoard()
    for u in range(1, 12):
        board.add(status(u, 5, digest=f"{5:064d}"))
    for u in range(1, 6):  # decision 6 is still arriving
        board.add(status(u, 6, digest=f"{6:064d}"))
    assert board.common_index() == 5
    assert board.agreement().agree
    assert board.agreement().decision_index == 5
    assert board.latest.decision_index == 6


def test_final_status_files_round_trip(tmp_path: Path) -> None:
    theta = (0.1, -1 / 3, 2.0**-40)
    for u in range(1, 12):
        write_final_status(tmp_path, replace(status(u, 9, theta=theta), cycle=3000,
                                             time_over=True))
    finals = read_final_statuses(tmp_path)
    assert sorted(finals) == list(range(1, 12))
    assert list(finals[3].theta) == list(theta)  # read from theta_hex
    assert Agreement(tuple(range(1, 12)), finals).agree


def test_a_final_status_round_trips_exactly(tmp_path: Path) -> None:
    # Values whose decimal form is a trap: 0.1, a third, a subnormal, -0.0, infinity.
    theta = (0.1, -1 / 3, 5e-324, -0.0, 1e300, -math.inf, 2.0**-40)
    final = PlayerStatus(unum=4, cycle=36000, decision_index=2**40 + 3, plan_id=-1,
                         plan_name="", stage=-1, theta=theta, digest="f" * 64,
                         time_over=False)
    record = final.to_record()
    assert PlayerStatus.from_record(record) == final
    write_final_status(tmp_path, final)
    read = read_final_statuses(tmp_path)[4]
    assert read == final
    assert [w.hex() for w in read.theta] == [w.hex() for w in theta]  # every bit, -0.0's sign
    assert json.loads(final_status_path(tmp_path, 4).read_text()) == json.loads(
        json.dumps(record))
    live = replace(final, time_over=None)  # a PlanStatus: no time_over in its record
    assert "time_over" not in live.to_record()
    assert PlayerStatus.from_record(live.to_record()) == live
    with pytest.raises(ValueError, match="time_over"):
        write_final_status(tmp_path, live)


# A final status file as the player nodes have always written it, byte for byte.
TODAYS_FILE = (
    '{"unum":3,"cycle":3000,"time_over":true,"decision_index":9,"plan_id":3,'
    '"plan_name":"centre_3","stage":1,"theta":[0.1,-0.3333333333333333,'
    '9.094947017729282e-13],"theta_hex":["0x1.999999999999ap-4","-0x1.5555555555555p-2",'
    '"0x1.0000000000000p-40"],"digest":"' + "d" * 64 + '"}\n')


def test_a_final_status_file_of_todays_format_reads_and_is_written_alike(
        tmp_path: Path) -> None:
    final_status_path(tmp_path, 3).write_text(TODAYS_FILE)
    expected = replace(status(3, 9, theta=(0.1, -1 / 3, 2.0**-40)), cycle=3000,
                       time_over=True)
    assert read_final_statuses(tmp_path) == {3: expected}
    out = tmp_path / "again"
    out.mkdir()
    write_final_status(out, expected)
    assert final_status_path(out, 3).read_text() == TODAYS_FILE


@pytest.mark.parametrize(("text", "why"), [
    ("[1, 2]", "a JSON object, not list"),
    (TODAYS_FILE.replace('"digest":', '"digets":'), "no 'digest'"),
    (TODAYS_FILE.replace('"unum":3', '"unum":"3"'), "unum is '3', not int"),
    (TODAYS_FILE.replace('"stage":1', '"stage":true'), "stage is True, not int"),
    (TODAYS_FILE.replace('"time_over":true', '"time_over":1'), "time_over is 1, not bool"),
    (TODAYS_FILE.replace('"unum":3', '"unum":12'), "unum 12 is not in 1..11"),
    (TODAYS_FILE.replace('"cycle":3000', '"cycle":-1'), "cycle -1 is negative"),
    (TODAYS_FILE.replace("0x1.999999999999ap-4", "0x1.9zp-4"), "no float.hex"),
    (TODAYS_FILE.replace("[0.1,", "[0.2,"), "is not theta_hex"),
    (TODAYS_FILE.replace('"theta":[', '"theta":["x",'), "not a list of numbers"),
])
def test_a_malformed_final_status_is_refused_and_left_out(tmp_path: Path, text: str,
                                                         why: str) -> None:
    with pytest.raises(ValueError, match=why):
        PlayerStatus.from_record(json.loads(text))
    final_status_path(tmp_path, 3).write_text(text)
    final_status_path(tmp_path, 5).write_text(TODAYS_FILE)  # player 3's status, not 5's
    final_status_path(tmp_path, 6).write_text(TODAYS_FILE[:40])  # cut short: not JSON
    assert read_final_statuses(tmp_path) == {}


def test_a_final_status_without_theta_hex_takes_theta() -> None:
    record = json.loads(TODAYS_FILE)
    del record["theta_hex"]
    assert PlayerStatus.from_record(record).theta == (0.1, -1 / 3, 2.0**-40)
    del record["theta"]
    with pytest.raises(ValueError, match="neither 'theta_hex' nor 'theta'"):
        PlayerStatus.from_record(record)


def test_goal_rate_windows() -> None:
    summary = {"cycles": 3100, "goals": [[300, "left"], [301, "right"], [3100, "left"]]}
    minutes, left, right = goal_rate_windows(summary, 30.0)
    # 10 windows of 300 cycles; the last 100 cycles are merged into the 10th.
    assert len(minutes) == 11 and minutes[-1] == pytest.approx(3100 / 600)
    assert left[0] == pytest.approx(100 / 30) and right[1] == pytest.approx(100 / 30)
    assert left[-1] == pytest.approx(100 / 40)
    assert sum(left[1:-1]) == 0


def test_goal_rate_png(tmp_path: Path) -> None:
    summary = {"cycles": 1200, "goals": [[100, "left"]], "score": [1, 0], "seed": 1,
               "mode": "lockstep"}
    path = plot_goal_rate(summary, tmp_path / "goal_rate.png", 30.0, ("psp", "opp_a"))
    assert path.read_bytes()[:4] == b"\x89PNG"


def test_swaps_are_placed_where_the_new_opponent_took_over(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    # Asked at the last reported cycles 380 and 900; the opponent missed 402-410 and
    # 905-907 (the old one gone, the new one starting), and 1500 (a crash, no swap).
    summary = {"cycles": 2400, "goals": [[100, "left"]], "score": [1, 0], "seed": 1,
               "mode": "lockstep",
               "misses": {"right_gaps": [[402, 410], [905, 907], [1500, 1500]]}}
    swaps = [(380, "opp_b"), (900, "idle")]
    assert swap_cycles(summary, swaps) == [(411, "opp_b"), (908, "idle")]
    assert swap_cycles(summary, [(2000, "opp_a")]) == [(2000, "opp_a")]  # no gap after
    # A swap that left no gap does not take the next swap's; an unknown asked-at cycle
    # (before the referee's first /diagnostics) still names the opponent.
    assert swap_cycles({"misses": {"right_gaps": [[3010, 3013]]}},
                       [(1000, "opp_b"), (3000, "opp_a")]) == [(1000, "opp_b"),
                                                               (3014, "opp_a")]
    assert swap_cycles({"cycles": 10}, [(None, "opp_b")]) == [(0, "opp_b")]

    import matplotlib.pyplot as plt

    shown = []  # the figure, as plot_goal_rate closes it
    real_close = plt.close
    monkeypatch.setattr(plt, "close", lambda fig: (shown.append(fig), real_close(fig)))
    plot_goal_rate(summary, tmp_path / "goal_rate.png", 30.0, ("psp", "opp_a"), swaps)
    ax = shown[0].axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["psp (left): 1 goal", "opp_a → opp_b → idle (right): 0 goals"]
    assert [t.get_text() for t in ax.texts] == [" opp_b", " idle"]
    assert [line.get_xdata()[0] for line in ax.lines] == [pytest.approx(411 / 600),
                                                          pytest.approx(908 / 600)]


def test_match_config_learning_keys() -> None:
    cfg = load_match_config(None, home="psp", learning={"update_every": 10})
    assert cfg.learner_settings()["update_every"] == 10
    with pytest.raises(ConfigError, match="update_evry"):
        load_match_config(None, home="psp", learning={"update_evry": 10}).learner_settings()
    with pytest.raises(ConfigError, match="planning home team"):
        load_match_config(None, home="non-planning", learning={"update_every": 10})
