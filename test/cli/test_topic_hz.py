"""``topic hz``'s report (psp_ros.cli.topic.HzWindow), as ``ros2 topic hz`` prints it."""

from __future__ import annotations

from psp_ros.cli.topic import HzWindow


def test_report_gives_rate_gaps_and_window_of_the_arrivals() -> None:
    w = HzWindow(window=10)
    for t in (0.0, 0.1, 0.3, 0.4):  # gaps 0.1, 0.2, 0.1: mean 0.4/3
        w.arrived(t)
    lines = w.report().split("\n")
    assert lines[0] == "average rate: 7.500"
    # pstdev of (0.1, 0.2, 0.1) = sqrt(2/900) = 0.04714
    assert lines[1] == "\tmin: 0.100s max: 0.200s std dev: 0.04714s window: 4"


def test_a_stopped_topic_reports_no_new_messages_not_its_old_rate() -> None:
    w = HzWindow(window=10)
    for t in (0.0, 0.5, 1.0):
        w.arrived(t)
    assert w.report().startswith("average rate: 2.000")
    assert w.report() == "no new messages"  # nothing arrived since
    w.arrived(1.25)
    assert w.report().startswith("average rate: 2.400")  # gaps .5 .5 .25: 3 / 1.25


def test_one_message_is_not_a_rate_and_the_window_keeps_the_last_n_gaps() -> None:
    w = HzWindow(window=2)
    w.arrived(0.0)
    assert w.report() == "no new messages"
    for t in (1.0, 1.1, 1.2):
        w.arrived(t)
    assert w.report().endswith("window: 3")  # 2 gaps: 1.0→1.1→1.2
    assert w.report() == "no new messages"
