"""Agreement of the players' statuses, the team status table, the goal-rate windows: no ROS."""

from __future__ import annotations

from pathlib import Path

import pytest

from psp_ros.cli.team import format_table
from psp_ros.config import ConfigError
from psp_ros.launch.config import load_match_config
from psp_ros.launch.report import goal_rate_windows, plot_goal_rate, swap_cycles
from psp_ros.ros.status import (
    Agreement,
    StatusBoard,
    final_status_record,
    read_final_statuses,
    write_final_status,
)


def status(unum: int, index: int, digest: str = "d" * 64, theta=(0.5, -0.25, 0.0)) -> dict:
    return {"unum": unum, "decision_index": index, "plan_id": 3, "plan_name": "centre_3",
            "stage": 1, "theta": list(theta), "digest": digest, "cycle": 10 * index}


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
    assert board.latest["decision_index"] == 6


def test_final_status_files_round_trip(tmp_path: Path) -> None:
    theta = (0.1, -1 / 3, 2.0**-40)
    for u in range(1, 12):
        write_final_status(tmp_path, final_status_record(u, 3000, True, status(u, 9,
                                                                            theta=theta)))
    finals = read_final_statuses(tmp_path)
    assert sorted(finals) == list(range(1, 12))
    assert [float.fromhex(h) for h in finals[3]["theta_hex"]] == list(theta)
    assert Agreement(tuple(range(1, 12)), finals).agree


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
