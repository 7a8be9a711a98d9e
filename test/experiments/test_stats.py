"""The experiment summary against values computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from psp_ros.experiments.spec import ExperimentSpec, Method
from psp_ros.experiments.stats import MethodCurve, mean_ci, summarise


def _curve(rates: list[list[float]]) -> MethodCurve:
    arr = np.array(rates)
    hours = (np.arange(arr.shape[1]) + 1) * 0.5
    mean, half = mean_ci(arr)
    return MethodCurve("m", hours, arr, mean, half, None)


def test_start_end_and_last_quarter_by_hand() -> None:
    # 4 simulated hours in 30-minute windows: 8 windows, 2 per hour, the last quarter
    # is the last 2 windows (1 h).
    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),), hours=4,
                          window_minutes=30, seeds=(1, 2))
    rates = [[1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 4.0, 6.0],
             [2.0, 3.0, 2.0, 2.0, 3.0, 3.0, 5.0, 4.0]]
    m = summarise(spec, [_curve(rates)])["methods"]["m"]
    # mean of the whole run: seeds 23/8 = 2.875 and 24/8 = 3.0 -> 2.9375 (stored 2.938 or
    # 2.937); CI 12.706 * sd 0.08839 / sqrt 2 = 0.794.
    assert m["mean"] == pytest.approx(2.9375, abs=6e-4)
    assert m["mean_ci95"] == pytest.approx(0.794, abs=1e-3)
    # start: seeds 1.5 and 2.5 -> 2.0; CI t(1) = 12.706 * sd 0.7071 / sqrt 2 = 6.353.
    assert m["start"] == 2.0 and m["start_ci95"] == pytest.approx(6.353, abs=1e-3)
    # end (last hour): 5.0 and 4.5 -> 4.75, CI 12.706 * 0.35355 / 1.41421 = 3.1765.
    assert m["end"] == 4.75 and m["end_ci95"] == pytest.approx(3.177, abs=1e-3)
    # The last quarter of 8 windows is 2 windows: here the same hour.
    assert (m["final"], m["final_hours"]) == (4.75, 1.0)
    assert m["rise"] == 2.75


def test_last_quarter_is_longer_than_the_last_hour_in_a_long_run() -> None:
    # 8 h in 1-hour windows: the last quarter is 2 windows (2 h), the end is 1 window.
    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),), hours=8,
                          window_minutes=60, seeds=(1, 2, 3))
    rates = [[0.0] * 6 + [2.0, 4.0], [0.0] * 6 + [3.0, 3.0], [0.0] * 6 + [1.0, 5.0]]
    m = summarise(spec, [_curve(rates)])["methods"]["m"]
    assert m["end"] == 4.0 and m["final"] == 3.0 and m["final_hours"] == 2.0
    # Per seed the last quarter is 3, 3, 3: no spread, so no interval.
    assert m["final_ci95"] == 0.0


def test_a_run_shorter_than_two_hours_splits_start_and_end_in_halves() -> None:
    # 1 simulated hour in 15-minute windows: an hour would be every window for both
    # start and end (rise 0 by construction). Halves: 2 windows each.
    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),), hours=1,
                          window_minutes=15, seeds=(1, 2))
    rates = [[1.0, 3.0, 4.0, 6.0], [3.0, 3.0, 4.0, 4.0]]
    hours = (np.arange(4) + 1) * 0.25
    mean, half = mean_ci(np.array(rates))
    m = summarise(spec, [MethodCurve("m", hours, np.array(rates), mean, half, None)]
                  )["methods"]["m"]
    # start: seeds (1+3)/2 = 2 and 3 -> 2.5; end: 5 and 4 -> 4.5; each over 0.5 h.
    assert (m["start"], m["end"], m["rise"], m["span_hours"]) == (2.5, 4.5, 2.0, 0.5)
    assert m["short_run"] is True
    # start CI: 12.706 * sd(2, 3) 0.70711 / sqrt 2 = 6.353.
    assert m["start_ci95"] == pytest.approx(6.353, abs=1e-3)
    # The 2-window smoothed mean curve: 2.5, 3.5, 4.5; 90 % of 4.5 is 4.05: reached by
    # the windows ending at 1.0 h.
    assert m["hours_to_90"] == 1.0


def test_a_run_of_two_hours_or_more_keeps_the_first_and_last_hour() -> None:
    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),), hours=2,
                          window_minutes=30, seeds=(1,))
    rates = [[1.0, 2.0, 3.0, 5.0]]
    hours = (np.arange(4) + 1) * 0.5
    mean, half = mean_ci(np.array(rates))
    m = summarise(spec, [MethodCurve("m", hours, np.array(rates), mean, half, None)]
                  )["methods"]["m"]
    assert (m["start"], m["end"], m["span_hours"], m["short_run"]) == (1.5, 4.0, 1.0, False)


def test_a_window_that_does_not_divide_an_hour_is_not_a_short_run() -> None:
    # 25-minute windows: an "hour" is round(60 / 25) = 2 windows, 50 minutes.
    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),), hours=20,
                          window_minutes=25, seeds=(1,))
    rates = np.ones((1, 48))
    mean, half = mean_ci(rates)
    hours = (np.arange(48) + 1) * 25 / 60
    m = summarise(spec, [MethodCurve("m", hours, rates, mean, half, None)])["methods"]["m"]
    assert m["short_run"] is False and m["span_hours"] == 0.8333


@pytest.mark.parametrize(("windows", "seeds"), [(1, 2), (1, 1), (3, 2)])
def test_the_plot_draws_every_curve_even_of_one_point(tmp_path, monkeypatch, windows,
                                                      seeds) -> None:
    """A run of one window gives one point per method: a line and a band of one point
    draw nothing, so it is a marker (with its interval as an error bar)."""
    import matplotlib.pyplot as plt

    from psp_ros.experiments import stats

    spec = ExperimentSpec("x", "t", "opp_a", (Method("m", "non-planning"),),
                          hours=0.5 * windows, window_minutes=30, seeds=tuple(range(seeds)))
    rates = [[1.0 + s + w for w in range(windows)] for s in range(seeds)]
    axes = []
    monkeypatch.setattr(plt, "close", lambda fig: axes.append(fig.axes[0]))
    stats.plot(spec, [_curve(rates)], tmp_path / "x.png")
    assert (tmp_path / "x.png").stat().st_size > 0
    (ax,) = axes
    from matplotlib.collections import PolyCollection

    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    if windows == 1:  # a marker, its interval as an error bar (none for one seed), no band
        (bar,) = ax.containers
        point = bar.lines[0]
        assert list(point.get_xdata()) == [0.5] and point.get_marker() == "o"
        assert bar.has_yerr == (seeds > 1) and not bands
    else:
        assert not ax.containers and len(bands) == 1
        (line,) = ax.get_lines()
        assert len(line.get_xdata()) == windows


@pytest.mark.parametrize(("hours", "text"), [
    (20.0, "20 h"), (1.5, "1.5 h"), (1.0, "1 h"), (1000.0, "1000 h"), (0.8333, "50 min"),
    (0.0025, "0.15 min"),
    (0.0, "0 h")])
def test_spans_read_in_hours_or_minutes(hours, text) -> None:
    from psp_ros.experiments.stats import hours_text

    assert hours_text(hours) == text
