"""``psp-ros bench soak``: the 20 % mark, the end, the growth, the samples, bad options."""

from __future__ import annotations

import argparse
import io
import os
from pathlib import Path

import pytest

from psp_ros.cli import bench_soak
from psp_ros.cli.bench_soak import (
    ProcSample,
    Sample,
    Sampler,
    end_index,
    growth_pct,
    load_samples,
    mark_index,
    parse_status,
    read_proc,
    soak_figures,
)
from psp_ros.cli.main import main


def sample(t: float, cycle: int | None, **procs: tuple[int, int, int, int]) -> Sample:
    return Sample(t, cycle, {n: ProcSample(*p) for n, p in procs.items()})


def test_growth_in_percent() -> None:
    assert growth_pct(100_000, 105_000) == 5.0
    assert growth_pct(200, 190) == -5.0
    assert growth_pct(18, 18) == 0.0
    assert growth_pct(0, 0) == 0.0
    assert growth_pct(0, 3) == float("inf")


def test_the_mark_is_the_first_sample_at_a_fifth_of_the_cycles() -> None:
    samples = [sample(0, None), sample(5, 0), sample(10, 1_900), sample(15, 2_000),
               sample(20, 2_600)]
    assert mark_index(samples, 10_000) == 3  # cycle 2,000 is 20 % of 10,000
    assert mark_index(samples, 12_000) == 4  # 2,400: the next sample after it
    with pytest.raises(ValueError, match="no sample at or after cycle 2800"):
        mark_index(samples, 14_000)


def test_the_end_is_the_last_sample_the_referee_stepped_on_from() -> None:
    # The referee's last /diagnostics said 10,000 (TIME_OVER) twice: those samples may
    # have caught the nodes closing down; the last one before them had all nodes playing.
    samples = [sample(0, 0), sample(5, 9_100), sample(10, 9_800), sample(15, 10_000),
               sample(20, 10_000)]
    assert end_index(samples) == 2
    # Two samples at the same cycle (the referee's diagnostics come every second):
    # the later one is still before a higher cycle.
    assert end_index([sample(0, 5), sample(1, 5), sample(2, 9)]) == 1
    with pytest.raises(ValueError):
        end_index([sample(0, 7), sample(5, 7)])


def test_figures_growth_per_process_from_the_mark_to_the_end() -> None:
    # (pid, rss kB, anon kB, fds); 10,000 cycles: the mark at 2,000, the end at 9,800.
    samples = [
        sample(0, 0, referee=(10, 90_000, 40_000, 18), player_1=(11, 80_000, 30_000, 18)),
        sample(5, 2_000, referee=(10, 100_000, 50_000, 18), player_1=(11, 80_000, 30_000, 20),
               launcher=(1, 50_000, 20_000, 21)),
        sample(10, 6_000, referee=(10, 104_000, 53_000, 18),
               player_1=(11, 82_000, 31_000, 20), launcher=(1, 60_000, 30_000, 21)),
        sample(15, 9_800, referee=(10, 103_000, 52_000, 18), player_1=(12, 81_000, 30_300, 21),
               launcher=(1, 70_000, 40_000, 21)),
        sample(20, 10_000, referee=(10, 60_000, 30_000, 6), player_1=(12, 60_000, 30_000, 6),
               launcher=(1, 70_000, 40_000, 21)),
    ]
    fig = soak_figures(samples, 10_000)
    assert (fig["mark_cycle"], fig["end_cycle"], fig["samples_after_mark"]) == (2_000, 9_800, 3)
    assert (fig["mark_t_s"], fig["end_t_s"]) == (5.0, 15.0)
    assert list(fig["processes"]) == ["referee", "player_1", "launcher"]
    ref = fig["processes"]["referee"]
    assert ref == {"rss_kb_mark": 100_000, "rss_kb_end": 103_000, "rss_kb_peak": 104_000,
                   "rss_growth_pct": 3.0, "rss_anon_growth_pct": 4.0, "fds_mark": 18,
                   "fds_end": 18, "fd_growth_pct": 0.0, "restarted": False}
    p1 = fig["processes"]["player_1"]
    assert (p1["rss_growth_pct"], p1["rss_anon_growth_pct"]) == (1.25, 1.0)
    assert (p1["fd_growth_pct"], p1["restarted"]) == (5.0, True)  # 20 -> 21 fds, new pid
    # The launcher grew 40 %, but it is reported, not held to the goal; player_1's fds
    # grew 5 %, which is not under 5 %.
    assert fig["processes"]["launcher"]["rss_growth_pct"] == 40.0
    assert (fig["max_rss_growth_pct"], fig["max_fd_growth_pct"]) == (3.0, 5.0)
    assert fig["max_growth_pct"] == 5.0
    assert fig["all_under_goal"] is False
    assert fig["missing"] == []
    assert soak_figures(samples, 10_000, goal_pct=5.01)["all_under_goal"] is True


def test_figures_need_a_sample_after_the_mark() -> None:
    samples = [sample(0, 0, referee=(1, 1, 1, 1)), sample(5, 9_000, referee=(1, 1, 1, 1)),
               sample(10, 10_000, referee=(1, 1, 1, 1))]
    with pytest.raises(ValueError, match="nothing to compare it with"):
        soak_figures(samples, 10_000)
    # While the match runs, the progress line compares the mark with the last sample.
    assert soak_figures(samples, 10_000, end=-1)["end_cycle"] == 10_000


def test_parse_the_launchers_status_line() -> None:
    line = ("cycle 2799 (280 s)  play_on  score 9-0 v opp_a  goals/100s 3.22-0.00  "
            "theta@54 [-2.247, +6.093, +1.384]  agree 11/11 @54  misses 3  210.7 cycles/s")
    assert parse_status(line) == (2799, 3, 210.7)
    assert parse_status("something else") == (None, None, None)


def test_read_proc_of_this_process_and_of_a_zombie(tmp_path: Path) -> None:
    me = read_proc(os.getpid())
    assert me is not None and me.pid == os.getpid()
    assert me.rss_kb >= me.rss_anon_kb > 0 and me.fds >= 3
    zombie = tmp_path / "42"
    (zombie / "fd").mkdir(parents=True)
    (zombie / "status").write_text("Name:\tpython\nState:\tZ (zombie)\n")
    assert read_proc(42, tmp_path) is None
    assert read_proc(43, tmp_path) is None  # gone


def test_sampler_follows_a_restarted_node_by_name_and_prints_progress(tmp_path: Path) -> None:
    now = [100.0]
    err = io.StringIO()
    sampler = Sampler(10_000, tmp_path / "samples.jsonl", err, progress_every=30.0,
                      sample_every=5.0, clock=lambda: now[0])
    me = os.getpid()
    line = "cycle {}  play_on  misses 0  200.0 cycles/s"
    assert sampler.tick(line.format(0), {"referee": me}) is not None
    now[0] += 2.0
    assert sampler.tick(line.format(400), {"referee": me}) is None  # under 5 s: no sample
    now[0] += 3.0
    s = sampler.tick(line.format(2_000), {"referee": me, "player_1": 999_999_999})
    assert s is not None and s.cycle == 2_000 and set(s.procs) == {"referee"}  # no such pid
    assert err.getvalue() == ""
    now[0] += 30.0
    sampler.tick(line.format(7_000), {"referee": os.getppid()})
    lines = err.getvalue().splitlines()
    assert lines[0] == f"referee runs again with pid {os.getppid()} (was {me}): followed by name"
    assert lines[1].startswith("soak: cycle 7,000/10,000 (70 %)  200.0 cycles/s  misses 0  RSS ")
    assert "since the 20 % mark: max RSS referee" in lines[1]
    assert lines[1].endswith("0:35 so far  about 0:15 left")
    # Every sample is in the file, in memory only the mark's (cycle 2,000, 20 %).
    assert sampler.count == 3 and sampler.mark is s
    back = load_samples(tmp_path / "samples.jsonl")
    assert [x.cycle for x in back] == [0, 2_000, 7_000]
    assert back[1] == Sample(round(s.t, 2), 2_000, s.procs)


def args(**kw: object) -> argparse.Namespace:
    base = {"cycles": 72_000, "seed": 1, "players_per_process": 1, "progress_every": 30.0,
            "sample_every": 5.0, "run_dir": None}
    return argparse.Namespace(**{**base, **kw})


def test_bad_values_are_refused_before_anything_starts(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="--cycles must be >= 1000, got 500"):
        bench_soak.run(args(cycles=500))
    with pytest.raises(ValueError, match=r"--sample-every must be >= 0.5"):
        bench_soak.run(args(sample_every=0.1))
    (tmp_path / "old.log").write_text("an earlier run")
    with pytest.raises(ValueError, match="not a new or empty folder"):
        bench_soak.run(args(run_dir=tmp_path))


def exit_code(argv: list[str]) -> int | str | None:
    """main()'s exit status: returned (a value run() refused) or raised (argparse)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


@pytest.mark.parametrize("argv", [
    ["--cycles", "10"], ["--cycles", "many"], ["--players-per-process", "3"],
    ["--seed", "-1"], ["--sample-every", "0"], ["--sample-every", "0.2"],
])
def test_bad_options_get_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert exit_code(["bench", "soak", *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("psp-ros bench soak: error: ") and "Traceback" not in err
