"""``psp-ros experiment``'s progress without a terminal (log file, nohup, CI): a line
at every tenth of the cycles or a minute after the last, with the time left."""

from __future__ import annotations

import io

from psp_ros.cli.experiment import ProgressLines


def test_a_line_each_tenth_or_minute_with_the_time_left() -> None:
    now = [100.0]
    out = io.StringIO()
    lines = ProgressLines("fig5", out, clock=lambda: now[0])
    lines.update(200, 1000)  # runs finished earlier, reused: done, but not timed
    lines.update(50, 1000)   # 25 %: no new tenth since 20 % was done from the start
    assert out.getvalue() == ""
    now[0] += 30.0
    lines.update(50, 1000)   # 30 %: 100 cycles played in 30 s, 700 left
    assert out.getvalue() == "fig5: 30 % (300 of 1,000 cycles), 30 s so far, about 3.5 min left\n"
    now[0] += 61.0
    lines.update(1, 1000)    # a minute on, no new tenth: a line all the same
    assert out.getvalue().splitlines()[-1] == (
        "fig5: 30 % (301 of 1,000 cycles), 1.5 min so far, about 10.5 min left")
    now[0] += 1.0
    lines.update(1, 1000)
    assert len(out.getvalue().splitlines()) == 2
    now[0] += 10.0
    lines.update(698, 1000)
    assert out.getvalue().splitlines()[-1] == (
        "fig5: 100 % (1,000 of 1,000 cycles), 1.7 min so far, about 0 s left")
