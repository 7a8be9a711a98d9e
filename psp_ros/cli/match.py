"""``psp-ros match``: a headless match (learning, for psp), its result, optional pictures."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

from tqdm import tqdm

from psp_ros.args import (
    given_path,
    not_found_text,
    output_problem,
    positive_float,
    seed,
    user_path,
    weights,
)
from psp_ros.config import config_dir, did_you_mean
from psp_ros.experiments.match import Match
from psp_ros.experiments.metrics import WindowedRate
from psp_ros.learning import LearnerConfig, PSPLearner, load_learner_config
from psp_ros.learning.config import theta_stays_note, theta_updates
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.render import render_gif, render_png
from psp_ros.sim.state import CYCLES_PER_SECOND, WorldState
from psp_ros.sim.summary import headless_summary, learner_record, summary_line, summary_text
from psp_ros.teams import build_team, team_names
from psp_ros.teams.factory import PLANNING_TEAMS
from psp_ros.teams.planning import FeatureCountError, PlanningTeam


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "match", help="play a headless match (psp learns while it plays)",
        description="Play a headless match (no ROS graph): prints goals per 100 s per window "
                    "and, for psp, theta; the final score at the end.")
    p.add_argument("--home", default="non-planning",
                   help=f"left (our) team: one of {', '.join(team_names())}")
    p.add_argument("--away", default="opp_a", help="right team (the opponent)")
    p.add_argument("--seconds", type=positive_float, default=600.0,
                   help="simulated seconds to play (default 600)")
    p.add_argument("--seed", type=seed, default=1, help="match seed (default 1)")
    p.add_argument("--config", type=given_path, default=None,
                   help="simulator YAML (default: config/sim.yaml)")
    g = p.add_argument_group("planning teams (psp, random-plans; the learning options: psp "
                             "only)")
    g.add_argument("--pool", type=given_path, help="plan pool folder or .plan file, from the "
                   "working directory or config/ (default: config/planning.yaml's, "
                   "plans/pool30)")
    g.add_argument("--learning", type=given_path,
                   help="psp: learner YAML (default config/learning.yaml)")
    g.add_argument("--policy-in", type=given_path, metavar="YAML",
                   help="psp: continue from a saved (legacy) policy, e.g. one learned on "
                        "pool30: its theta and learner state, with this run's --learning "
                        "and --seed")
    g.add_argument("--reset-trace", action="store_true",
                   help="psp, with --policy-in: keep theta, restart z, Delta and the "
                        "reward baseline (a new opponent)")
    g.add_argument("--policy-out", type=given_path, metavar="YAML",
                   help="psp: save the learned policy at the end")
    g.add_argument("--theta", type=weights, metavar="W1,W2,W3",
                   help="psp: hold theta fixed at these weights (left sideline, right "
                        "sideline, goal; no learning), to see what one policy scores; "
                        "not held to max_theta_norm, which caps learned updates; "
                        "write --theta=-16,-16,0 when the first weight is negative")
    g.add_argument("--plan-stats", action="store_true",
                   help="print, per plan, how often it was started and how its runs ended")
    p.add_argument("--window", type=positive_float, default=900.0,
                   help="report goals per 100 s every this many simulated seconds "
                        "(default 900: the paper's 15 minutes)")
    p.add_argument("--render", type=given_path, metavar="PNG",
                   help="save a picture of the pitch at the end of the match")
    p.add_argument("--replay", type=given_path, metavar="GIF",
                   help="save an animation of the last --replay-seconds of the match")
    p.add_argument("--replay-seconds", type=positive_float, default=20.0,
                   help="length of the --replay animation (default 20 s)")
    p.add_argument("--json", action="store_true",
                   help="end with the summary as one JSON line (the record psp-ros launch "
                        "gives, without the list of goals)")
    p.add_argument("--summary-out", type=given_path, metavar="JSON",
                   help="write the full summary record (every goal) to this file, as a "
                        "launched match's summary.json")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


PICTURE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg")
ANIMATION_SUFFIXES = (".gif", ".apng", ".png")  # Pillow's writer


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse an output the match could not write before playing it, not after (a long
    learning match would lose its policy to a typo in a folder name)."""
    for option, path, suffixes in (("--policy-out", args.policy_out, (".yaml", ".yml")),
                                   ("--summary-out", args.summary_out, (".json",)),
                                   ("--render", args.render, PICTURE_SUFFIXES),
                                   ("--replay", args.replay, ANIMATION_SUFFIXES)):
        problem = None if path is None else output_problem(path, suffixes)
        if problem:
            raise ValueError(f"{option} {path}: {problem}")


LEARNING_OPTIONS = (("--learning", "learning"), ("--policy-in", "policy_in"),
                    ("--reset-trace", "reset_trace"), ("--policy-out", "policy_out"))
PLANNING_OPTIONS = (("--pool", "pool"), ("--plan-stats", "plan_stats"))


def check_teams(args: argparse.Namespace) -> None:
    """Refuse an unknown team name (with the closest valid one) and an option the home
    team would ignore: only psp learns, only the planning teams have plans."""
    names = team_names()
    for option, name in (("--home", args.home), ("--away", args.away)):
        if name not in names:
            raise ValueError(f"{option}: unknown team {name!r}{did_you_mean(name, names)}; "
                             f"valid teams: {', '.join(names)}")
    for option, dest in LEARNING_OPTIONS:
        if getattr(args, dest) and args.home != "psp":
            raise ValueError(f"{option} needs --home psp (only psp learns; {args.home} "
                             f"does not)")
    for option, dest in PLANNING_OPTIONS:
        if getattr(args, dest) and args.home not in PLANNING_TEAMS:
            raise ValueError(f"{option} needs a planning home team (--home psp or "
                             f"random-plans), not {args.home}")
    if args.reset_trace and args.policy_in is None:
        raise ValueError("--reset-trace needs --policy-in (it keeps a saved policy's theta "
                         "and restarts its trace)")


def run(args: argparse.Namespace) -> int:
    check_teams(args)
    check_outputs(args)
    cfg = load_sim_config(args.config)
    cycles = round(args.seconds * CYCLES_PER_SECOND)
    learning = args.learning if args.theta is None else fixed_theta(args, cycles)

    pool = user_path(args.pool) if args.pool is not None else None
    if pool is not None and not pool.exists():
        raise ValueError(f"--pool: {not_found_text('plan pool', args.pool)}")

    def home(rng):
        return build_team(args.home, cfg, rng, pool=pool, policy=args.policy_in,
                          reset_trace=args.reset_trace, learning=learning)

    try:
        match = Match(home, args.away, cfg, args.seed)
    except FeatureCountError as exc:
        raise ValueError(f"{args.learning or config_dir() / 'learning.yaml'}: {exc}") from None
    window = WindowedRate(max(1, round(args.window * CYCLES_PER_SECOND)))
    keep = round(args.replay_seconds * CYCLES_PER_SECOND) if args.replay else 0
    frames: list[WorldState] = []
    team = match.home if isinstance(match.home, PlanningTeam) else None
    # psp's learner (random-plans has a chooser and no theta)
    learner = team.chooser if team is not None and isinstance(team.chooser, PSPLearner) \
        else None
    # This match's decisions: a legacy policy's learner counts those of its earlier runs.
    decided_before = team.chooser.decisions if team is not None else 0
    steps_before = learner.estimator.steps if learner is not None else 0  # the same, steps
    if learner is not None and args.theta is None:  # (--theta holds it on purpose)
        note = theta_stays_note(learner.config, cycles, steps_before)
        if note:
            print(f"note: {note}", file=sys.stderr, flush=True)
    bar = tqdm(total=cycles, unit="cyc", disable=args.quiet or None, file=sys.stderr,
               desc=f"{args.home} vs {args.away}", leave=False)
    step = max(1, cycles // 200)
    started = time.perf_counter()
    for k in range(cycles):
        state = match.step()
        rate = window.update(state.score[0])
        if rate is not None:
            line = f"{(k + 1) / CYCLES_PER_SECOND / 3600:6.2f} h  goals/100 s {rate:5.2f}"
            if team is not None:
                line += f"  decisions {team.chooser.decisions - decided_before}"
            if learner is not None:
                line += f"  theta {_fmt(learner.theta)}"
            tqdm.write(line, file=sys.stdout)
        if keep and k >= cycles - keep and k % 2 == 0:
            frames.append(state)
        if k % step == 0:
            bar.update(step)
            bar.set_postfix_str(f"{state.score[0]}-{state.score[1]}")
    bar.close()
    summary = headless_summary(match, time.perf_counter() - started)
    if team is not None:
        summary["learner"] = learner_fields(team)
    print(summary_text(summary, args.home, args.away))
    if team is not None:
        st = team.stats
        theta = "" if learner is None else f", theta {_fmt(learner.theta)}"
        print(f"plans: {sum(st.chosen.values())} started ({st.choices} chosen among several)"
              f"{theta}; endings: "
              + ", ".join(f"{k} {v}" for k, v in sorted(st.endings.items())))
        learned = summary["learner"]
        print(f"learner: decision {learned['decision_index']}, digest "
              f"{learned['digest'][:12]} (a launched match's players agree on these)")
        note = no_choice_note(team, cycles, steps_before)
        if note:
            print(f"note: {note}")
        if args.plan_stats:
            print(format_plan_stats(team))
    if args.policy_out:
        team.save_policy(args.policy_out)
        print(f"policy: {args.policy_out}")
    if args.render:
        render_png(match.state, args.render, cfg.pitch, args.home, args.away)
        print(f"picture: {args.render}")
    if args.replay:
        with tqdm(total=len(frames), unit="frame", disable=args.quiet or None,
                  file=sys.stderr, desc=f"replay {args.replay.name}", leave=False) as drawn:
            render_gif(frames, args.replay, cfg.pitch, args.home, args.away, fps=5,
                       progress=lambda _done: drawn.update())
        print(f"replay: {args.replay} ({len(frames)} frames)")
    if args.summary_out:
        args.summary_out.write_text(json.dumps(summary) + "\n")
        print(f"summary: {args.summary_out}")
    if args.json:
        print(summary_line(summary))
    return 0


def learner_fields(team: PlanningTeam) -> dict[str, Any]:
    """The planning team's learner at the end, as the players' final statuses give it
    in a launched match: its decision count, theta (exact, in hex) and digest."""
    chooser = team.chooser
    return learner_record(chooser.decisions, chooser.state_digest(),
                          chooser.theta if isinstance(chooser, PSPLearner) else None)


def no_choice_note(team: PlanningTeam, cycles: int, steps_before: int = 0) -> str | None:
    """Why a learning team's theta stayed where it was, when its pool gave it no choice.

    With one active plan at a decision the choice is forced and its score is 0, so
    theta only moves at decisions with two or more active plans. Said only of a match
    in which the learner, having taken ``steps_before`` steps before it, updated theta
    (``theta_stays_note`` says why it did not otherwise; not of a fixed ``--theta``)."""
    chooser = team.chooser
    if not isinstance(chooser, PSPLearner) or team.stats.choices:
        return None
    if theta_updates(chooser.config, cycles, steps_before) == 0:
        return None
    started = sum(team.stats.chosen.values())
    what = ("no plan of the pool was ever active" if not started else
            f"each of the {started} plans started was the only one active")
    return (f"{what}: the learner never chose, so theta could not move (it learns where "
            f"plans of the pool apply together; --plan-stats)")


def fixed_theta(args: argparse.Namespace, cycles: int) -> LearnerConfig:
    """The learner settings (``--learning`` or the default) with theta starting at
    ``--theta`` and never updated: the first update would come after the match. Any
    finite theta is taken, of any norm (max_theta_norm caps learned updates only)."""
    if args.home != "psp":
        raise ValueError(f"--theta needs --home psp (only psp has a theta, not {args.home})")
    if args.policy_in or args.policy_out:
        raise ValueError("--theta holds theta fixed: it takes no --policy-in or --policy-out")
    base = load_learner_config(args.learning or config_dir() / "learning.yaml")
    if len(args.theta) != base.n_features:
        raise ValueError(f"--theta needs {base.n_features} weights (left sideline, right "
                         f"sideline, goal), got {len(args.theta)}")
    # Not held to max_theta_norm: that caps where learning goes, and comparing fixed
    # policies beyond it is what --theta is for (docs/experiments.md, "What a fixed theta
    # scores"). The features are in [0, 1.05] (psp_ros/plans/features.py): theta . f / T
    # must stay finite.
    if not math.isfinite(2.0 * sum(abs(w) for w in args.theta) / base.temperature):
        raise ValueError(f"--theta {_fmt(args.theta)}: too large, theta . f would overflow "
                         f"(use weights far below 1e308)")
    return base.held_at(args.theta, cycles)


def format_plan_stats(team: PlanningTeam) -> str:
    """One line per plan started: runs, and the share of them ending each way."""
    runs: dict[str, dict[str, int]] = {}
    for (name, end), count in team.stats.by_plan.items():
        runs.setdefault(name, {})[end] = count
    endings = sorted({end for per in runs.values() for end in per})
    lines = [f"{'plan':34s} {'runs':>5s} " + " ".join(f"{e:>10s}" for e in endings)]
    for name, per in sorted(runs.items(), key=lambda kv: -sum(kv[1].values())):
        n = sum(per.values())
        lines.append(f"{name:34s} {n:5d} " + " ".join(f"{per.get(e, 0) / n:10.2f}"
                                                       for e in endings))
    return "\n".join(lines)


def _fmt(theta) -> str:
    """``[+1.000, -2.500, +0.000]``; a weight of a million or more in ``+1.000e+06``
    form (a fixed --theta may be any finite number)."""
    return "[" + ", ".join(f"{w:+.3f}" if abs(w) < 1e6 else f"{w:+.3e}" for w in theta) + "]"
