"""``psp-ros bench distributed`` names the transport its figures were measured on."""

from __future__ import annotations

import argparse
import json

import pytest

from psp_ros.cli.bench_distributed import transport_in_use


def test_transport_in_use_follows_the_environment() -> None:
    assert transport_in_use({}) == "UDPv4"
    assert transport_in_use({"FASTDDS_BUILTIN_TRANSPORTS": "SHM"}) == "SHM"
    # rmw_fastrtps installs shared memory + UDPv4 itself for the LOCALHOST range.
    local = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    assert transport_in_use(local).startswith("SHM+UDPv4")
    assert transport_in_use({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}) == "UDPv4"


def test_repeated_rounds_give_medians_and_the_rounds_own_ratio(monkeypatch, capsys) -> None:
    # Three rounds of (a, b, c) as a noisy machine gives them: the figures are the
    # medians, and b/a the median of each round's own ratio (0.5, 0.75, 0.6), not the
    # ratio of the medians (270 / 400).
    from psp_ros.cli import bench_distributed as bench

    rates = iter([400.0, 200.0, 600.0, 300.0, 225.0, 500.0, 450.0, 270.0, 700.0])
    seen: list[tuple[str, int]] = []

    def fake_measure(name, run_dir, with_daemon=False, with_monitor=False, **cfg):
        assert not with_daemon
        seen.append((name, cfg["players_per_process"]))
        assert cfg["node_scheduling"] == "normal"
        return {"cycles_per_second": next(rates), "cycles": cfg["max_cycles"],
                "wall_seconds": 1.0, "misses": {"total": 1 if name.startswith("full") else 0}}

    monkeypatch.setattr(bench, "measure", fake_measure)
    args = argparse.Namespace(cycles=500, repeat=3, seed=1, home="psp", daemon=False,
                              away="opp_b", run_dir=None, node_scheduling="normal")
    assert bench.run(args) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [n for n, _ in seen[:4]] == ["transport_ceiling_1", "full_13_processes_1",
                                        "players_in_one_process_1", "transport_ceiling_2"]
    assert [p for _, p in seen[:3]] == [1, 1, 11]
    assert out["a_transport_ceiling_cycles_per_s"] == 400.0
    assert out["b_full_13_processes_cycles_per_s"] == 225.0
    assert out["c_players_in_one_process_cycles_per_s"] == 600.0
    assert out["b_over_a"] == 0.6
    assert out["best"]["players_in_one_process"] == 700.0
    assert out["runs"]["transport_ceiling"] == [400.0, 300.0, 450.0]
    assert out["misses"] == {"transport_ceiling": 0, "full_13_processes": 3,
                             "players_in_one_process": 0}
    assert out["node_scheduling"] == "normal"
    assert (out["home"], out["away"]) == ("psp", "opp_b")  # what (b) and (c) played


def test_repeat_must_be_positive() -> None:
    from psp_ros.cli import bench_distributed as bench

    args = argparse.Namespace(cycles=500, repeat=0, seed=1, home="non-planning",
                              away="opp_a", run_dir=None, node_scheduling="batch",
                              daemon=False)
    with pytest.raises(ValueError, match="--repeat must be >= 1"):
        bench.run(args)


def test_three_rounds_by_default_and_the_daemon_round_gives_d_over_b(monkeypatch,
                                                                    capsys) -> None:
    """--daemon adds the full graph with the graph daemon beside it to every round; d/b
    is the median of the rounds' own ratios (0.9, 1.0, 0.8)."""
    from psp_ros.cli import bench_distributed as bench
    from psp_ros.cli.main import build_parser

    args = build_parser().parse_args(["bench", "distributed", "--daemon"])
    assert args.repeat == 3 and args.daemon
    rates = iter([400.0, 200.0, 600.0, 180.0, 300.0, 250.0, 500.0, 250.0,
                  450.0, 300.0, 700.0, 240.0])
    daemon_rounds: list[str] = []

    def fake_measure(name, run_dir, with_daemon=False, with_monitor=False, **cfg):
        if with_daemon:
            daemon_rounds.append(name)
            assert cfg["players_per_process"] == 1 and cfg["home"] == "psp"
        return {"cycles_per_second": next(rates), "cycles": cfg["max_cycles"],
                "wall_seconds": 1.0, "misses": {"total": 0}}

    monkeypatch.setattr(bench, "measure", fake_measure)
    assert bench.run(args) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0] == "bench distributed: 3 round(s) of 4 graphs, 2000 cycles each, interleaved"
    result = json.loads(out[-1])
    assert daemon_rounds == ["full_with_daemon_1", "full_with_daemon_2", "full_with_daemon_3"]
    assert result["d_over_b"] == 0.9
    assert result["d_full_with_daemon_cycles_per_s"] == 240.0
    assert result["b_full_13_processes_cycles_per_s"] == 250.0
