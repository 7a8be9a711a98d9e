"""``psp-ros bench network``: the lockstep match across two "hosts", with packet loss.

Root only. Two network namespaces joined by a veth pair (psp_ros.launch.netns) stand
in for two hosts: ``psp-ros launch --nodes referee,opponent`` runs in one, ``--nodes
players`` in the other, with the same match file, so every world state and every command
crosses the link. The same match is played at each loss level (default 0, 1 and 5 % of
the UDP datagrams crossing the link, dropped at random by nftables in the players'
namespace), in one run: ``--repeat N`` plays the levels N times interleaved (0, 1, 5,
0, 1, 5, ...), so that every round sees the same load on a shared machine; the figures
are then medians, and each ratio is the median of the rounds' own ratios to their
loss-free match.

The referee's lockstep wait is 1 s (``--lockstep-timeout``), not the launch default of
60 s, so that a lost sample not repaired within a second shows as a miss and a changed
match, not only as speed.

The last line is one JSON object: cycles/s per loss level (the referee's own rate,
kick-off to TIME_OVER), the ratios to loss-free, the misses, the datagrams the loss
rules dropped, whether every match ended in the same state (the headless match's, when
nothing was missed) and whether issue 25's goals are met: at least 0.6 of the loss-free
speed at 1 %, 0.3 at 5 %, and no miss.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
from pathlib import Path
from typing import Any

import yaml

from psp_ros.args import given_path, seed

GOALS = {1.0: 0.6, 5.0: 0.3}  # loss % -> the least ratio to loss-free speed (issue 25)


def loss_levels(text: str) -> list[float]:
    """``0,1,5`` as loss percentages (0..100, a tenth of a percent at the finest)."""
    try:
        levels = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        levels = []
    if not levels or any(not 0 <= v <= 100 or round(v * 10) != v * 10 for v in levels) \
            or len(set(levels)) != len(levels):
        raise argparse.ArgumentTypeError(
            f"expected distinct loss percentages in 0..100 (tenths at most), e.g. 0,1,5; "
            f"got {text!r}")
    return levels


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options of ``psp-ros bench network`` (registered by psp_ros.cli.bench)."""
    p.add_argument("--cycles", type=int, default=600,
                   help="cycles per match (default 600)")
    p.add_argument("--loss", type=loss_levels, default=[0.0, 1.0, 5.0], metavar="PERCENTS",
                   help="loss levels, %% of the UDP datagrams crossing the link "
                        "(default 0,1,5); the first is the reference of the ratios")
    p.add_argument("--repeat", type=int, default=1,
                   help="rounds of the loss levels, interleaved (default 1); the figures "
                        "are then medians")
    p.add_argument("--seed", type=seed, default=1)
    p.add_argument("--home", default="psp", help="the players' team (default psp)")
    p.add_argument("--away", default="opp_a", help="the opponent's team (default opp_a)")
    p.add_argument("--players-per-process", type=int, choices=(1, 11), default=1,
                   help="1: 11 player processes (default); 11: one")
    p.add_argument("--lockstep-timeout", type=float, default=1.0,
                   help="the referee's lockstep wait, s (default 1: a lost sample not "
                        "repaired within 1 s shows as a miss, where the launch default, "
                        "60 s, would only show it as speed)")
    p.add_argument("--timeout", type=float, default=None,
                   help="seconds one match may take before it is stopped as failed "
                        "(default 120 + cycles/2)")
    p.add_argument("--run-dir", type=given_path, default=None,
                   help="keep every match's logs here (default: a temporary folder)")
    p.set_defaults(func=run)


def _label(loss: float) -> str:
    return f"{loss:g}"


def run(args: argparse.Namespace) -> int:
    from psp_ros.launch import netns
    from psp_ros.launch.config import check_config, load_match_config
    from psp_ros.ros.transport import PROFILES_ENV, use_default_transport

    if args.cycles < 100:
        raise ValueError("--cycles must be >= 100")
    if args.repeat < 1:
        raise ValueError("--repeat must be >= 1")
    match = {"seed": args.seed, "home": args.home, "away": args.away,
             "max_cycles": args.cycles, "players_per_process": args.players_per_process,
             "lockstep_timeout": args.lockstep_timeout}
    check_config(load_match_config(None, **match))  # a bad team: one error, now
    reason = netns.unavailable_reason(loss=any(v > 0 for v in args.loss))
    if reason is not None:
        print(f"psp-ros bench network: error: {reason}")
        return 2
    env = netns.multihost_env(os.environ)  # what the launchers in the namespaces get
    use_default_transport(env)
    timeout = args.timeout if args.timeout is not None else 120.0 + args.cycles / 2
    levels = [_label(v) for v in args.loss]
    rates: dict[str, list[float]] = {k: [] for k in levels}
    misses = dict.fromkeys(levels, 0)
    dropped = dict.fromkeys(levels, 0)
    digests: set[str] = set()
    with tempfile.TemporaryDirectory(prefix="psp_bench_net_") as tmp, \
            netns.netns_pair() as pair:
        root = args.run_dir or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        match_file = root / "match.yaml"
        match_file.write_text(yaml.safe_dump(match, sort_keys=False))
        for round_ in range(args.repeat):
            for loss, label in zip(args.loss, levels, strict=True):
                pair.set_loss(round(loss * 10))
                name = f"loss_{label}" if args.repeat == 1 else f"loss_{label}_{round_ + 1}"
                (root / name).mkdir()
                result = netns.play_split(pair, match_file, root / name, env, timeout)
                s = result.summary
                if result.timed_out or s is None or result.referee_code != 0 \
                        or result.players_code != 0:
                    why = result.timed_out or (f"exit codes: referee side "
                                               f"{result.referee_code}, players side "
                                               f"{result.players_code}")
                    print(f"psp-ros bench network: error: the match at {label} % loss "
                          f"failed ({why}); its logs: {root / name}\n{result.logs(1500)}",
                          flush=True)
                    return 1
                rates[label].append(float(s["cycles_per_second"]))
                misses[label] += int(s["misses"]["total"])
                dropped[label] += result.dropped
                digests.add(str(s["state_digest"]))
                where = "" if args.repeat == 1 else f"round {round_ + 1}/{args.repeat}  "
                print(f"{where}loss {label:>4s} %  {rates[label][-1]:8.1f} cycles/s  "
                      f"({s['cycles']} cycles, misses {s['misses']['total']}, "
                      f"{result.dropped} datagrams dropped, state "
                      f"{str(s['state_digest'])[:16]})", flush=True)
    base = levels[0]
    medians = {k: statistics.median(v) for k, v in rates.items()}
    ratios = {k: statistics.median(r / b for r, b in zip(rates[k], rates[base], strict=True))
              for k in levels[1:]}
    goals = {_label(v): g for v, g in GOALS.items() if _label(v) in ratios}
    result_line: dict[str, Any] = {
        "bench": "network", "cycles": args.cycles, "repeat": args.repeat,
        "loss_percent": args.loss,
        "cycles_per_s": {k: round(v, 1) for k, v in medians.items()},
        "ratio_to_loss_free": {k: round(v, 3) for k, v in ratios.items()},
        "misses": misses, "dropped_datagrams": dropped,
        "same_final_state": len(digests) == 1,
        "goals": goals,
        "goals_met": args.loss[0] == 0 and all(ratios[k] >= g for k, g in goals.items())
        and not any(misses.values()) and len(digests) == 1,
        "profiles": env.get(PROFILES_ENV, ""),
        "home": args.home, "away": args.away,
        "players_per_process": args.players_per_process,
        "lockstep_timeout": args.lockstep_timeout,
    }
    if args.repeat > 1:
        result_line["runs"] = rates
    print(json.dumps(result_line))
    return 0
