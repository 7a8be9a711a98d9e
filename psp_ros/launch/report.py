"""What a launched match says when it is over: the referee's summary for a human, the
final theta and the agreement of the players' learners, the goal-rate plot
(RUN_DIR/goal_rate.png), the recorder's account of its bag, and the summary's JSON line.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from psp_ros.launch.processes import last_words
from psp_ros.sim.state import CYCLES_PER_SECOND
from psp_ros.sim.summary import learner_record, summary_line, summary_text

if TYPE_CHECKING:
    from psp_ros.launch.supervisor import Launcher
    from psp_ros.ros.status import Agreement

def report_match(launcher: Launcher, summary: dict[str, Any], code: int) -> int:
    """Print the end of a match whose referee left ``summary``; the launch's exit code
    (``code``, or 1 where the learners disagree or an asked-for bag is missing)."""
    cfg = launcher.cfg
    launcher.say(summary_text(summary, cfg.home, cfg.away))
    for (cycle, team), (asked, _) in zip(swap_cycles(summary, launcher.swaps),
                                         launcher.swaps, strict=True):
        # The swap line gave the cycle it was asked near; this is the first the new
        # opponent answered, where the plot marks it (known when the opponents'
        # answers had a gap: not when the lockstep wait covered the new one's start).
        if cycle != (asked or 0):
            launcher.say(f"opponent {team} played from cycle {cycle}")
    agreement = final_agreement(launcher)
    if not report_learners(launcher, summary, agreement) and code == 0:
        code = 1
    report_plot(launcher, summary)
    if not report_bag(launcher) and code == 0:
        code = 1  # asked for a recording, and there is none to read
    if launcher.json_line:
        record = dict(summary)
        learner = learner_fields(agreement, launcher.learns)
        if learner is not None:
            record["learner"] = learner
        print(summary_line(record), file=launcher.out, flush=True)
    return code


def report_part(launcher: Launcher, code: int) -> int:
    """Print the end of a launch that ran part of a match without its referee (``nodes``):
    the learners' final theta and agreement, and with ``--json`` one line with them; the
    exit code (``code``, or 1 where the learners disagree or none reached TIME_OVER)."""
    cfg = launcher.cfg
    parts = ", ".join(cfg.nodes)
    agreement = final_agreement(launcher) if cfg.runs("players") else None
    time_over = agreement is not None and bool(agreement.statuses) and all(
        s.time_over for s in agreement.statuses.values())
    launcher.say(f"{parts} ended (the match's summary is the referee's host's)")
    if agreement is not None and not report_learners(
            launcher, {"time_over": time_over}, agreement) and code == 0:
        code = 1
    if cfg.runs("players") and agreement is not None and not time_over and code == 0:
        launcher.say("error: the players stopped before TIME_OVER")
        code = 1
    if launcher.json_line:
        record: dict[str, Any] = {"nodes": list(cfg.nodes), "exit_code": code}
        if agreement is not None:
            record["agree"] = agreement.agree
            record["time_over"] = time_over
            learner = learner_fields(agreement, launcher.learns)
            if learner is not None:
                record["learner"] = learner
        print(json.dumps(record), file=launcher.out, flush=True)
    return code


def learner_fields(agreement: Agreement | None, learns: bool) -> dict[str, Any] | None:
    """The learners' decision count, theta (hex, if they ``learn``) and digest, as
    ``psp-ros match --json`` gives its team's; None without a learner status or where
    the players disagree."""
    if agreement is None or not agreement.agree or not agreement.statuses:
        return None
    status = agreement.statuses[min(agreement.statuses)]
    return learner_record(status.decision_index, status.digest,
                          status.theta if learns else None)


def final_agreement(launcher: Launcher) -> Agreement | None:
    """The Agreement of the players' final statuses (files), else of the live board."""
    from psp_ros.ros.status import Agreement, read_final_statuses

    finals = read_final_statuses(launcher.run_dir, launcher.cfg.players)
    board = launcher._board
    live = board is not None and board.latest is not None
    if finals:
        cycles = sorted({s.cycle for s in finals.values()})
        if len(cycles) > 1 and live:
            # Stopped mid-match: a player's learner state moves every cycle, so
            # players that stopped a cycle apart differ; compare what each
            # published at the last decision they all reached.
            launcher.say(f"stopped before the end, the players at cycles {cycles[0]}-"
                         f"{cycles[-1]}: checking the last decision all of them reported")
            return board.agreement()
        return Agreement(tuple(launcher.cfg.players), finals)
    if live:
        return board.agreement()
    return None


def report_learners(launcher: Launcher, summary: dict[str, Any],
                    agreement: Agreement | None) -> bool:
    """Print the final theta and whether the learners agree; False if they do not.

    Nothing to say (True) when the home team has no learner status. A match that
    reached TIME_OVER must end with every player at the same decision and digest.
    """
    if agreement is None:
        return True
    from psp_ros.ros.status import theta_text

    if launcher.learns:
        # theta moves every update_every cycles, the live line's at each decision:
        # say which moment this one is (the end, or the last decision all reported).
        statuses = agreement.statuses.values()
        cycles = {s.cycle for s in statuses}
        when = (f"at the end (cycle {cycles.pop()})"  # final statuses, all of one cycle
                if len(cycles) == 1 and all(s.time_over is not None for s in statuses)
                else f"at decision {agreement.decision_index}")
        theta = agreement.theta()
        launcher.say(f"theta {when}: {theta_text(theta, 6) if theta is not None else '?'}")
    launcher.say(agreement.text())
    run_dir = launcher.run_dir
    policies = sorted(run_dir.glob("policy_player_*.yaml"))
    if policies:
        when = "" if summary.get("time_over", False) else \
            ", each at its player's last cycle (stopped before TIME_OVER)"
        launcher.say(f"policies: {run_dir / 'policy_player_N.yaml'} ({len(policies)} "
                     f"files{when}); psp-ros match --policy-in or policy_in: reads one")
    return agreement.agree or not summary.get("time_over", False)


def report_plot(launcher: Launcher, summary: dict[str, Any]) -> None:
    cfg = launcher.cfg
    if cfg.plot_window <= 0 or not summary.get("cycles"):
        return
    try:
        plot_goal_rate(summary, launcher.plot_path, cfg.plot_window, (cfg.home, cfg.away),
                       swaps=launcher.swaps)
    except Exception as exc:  # a plot must never cost the match's result
        launcher.say(f"goal-rate plot not written: {type(exc).__name__}: {exc}")
        return
    launcher.say(f"goal-rate plot: {launcher.plot_path}")


def report_bag(launcher: Launcher) -> bool:
    """The recorder's own account of the bag (it has stopped by now), if recording;
    False when it ended without closing one (a killed recorder leaves no readable
    bag: rosbags writes the bag's index and metadata.yaml when it closes)."""
    recorder = launcher.children.get("recorder")
    if recorder is None:
        return True
    bag = launcher.bag_path
    text = recorder.log_path.read_text(errors="replace")
    at = text.rfind("bag: ")
    if at < 0 or not (bag / "metadata.yaml").is_file():
        launcher.say(f"error: the recorder ended without closing its bag (exit code "
                     f"{recorder.proc.returncode}{last_words(recorder.log_path)}): "
                     f"{bag} is not readable; see {recorder.log_path}")
        return False
    launcher.say(text[at:].rstrip() + f"\n  (psp-ros bag info {bag})")
    return True


def goal_rate_windows(summary: dict[str, Any], window_s: float
                      ) -> tuple[list[float], list[float], list[float]]:
    """(window edges in simulated minutes, left rates, right rates): goals per 100 s.

    Windows of ``window_s`` simulated seconds from kick-off; the rest of the match
    is a last, shorter window (merged into the one before if under half a window),
    its rate taken over its own length. A goal counts in the window of the cycle it
    was scored (start < cycle <= end).
    """
    from psp_ros.experiments.metrics import goals_in_windows, goals_per_100s

    cycles = int(summary.get("cycles", 0))
    if cycles <= 0:
        return [0.0], [], []
    width = max(1, round(window_s * CYCLES_PER_SECOND))
    edges = [*range(0, cycles, width), cycles]
    if len(edges) > 2 and edges[-1] - edges[-2] < width / 2:
        del edges[-2]
    goals = summary.get("goals", [])
    rates = {}
    for side in ("left", "right"):
        counts = goals_in_windows([c for c, s in goals if s == side], edges)
        rates[side] = [goals_per_100s(n, hi - lo)
                       for n, (lo, hi) in zip(counts, itertools.pairwise(edges), strict=True)]
    minutes = [e / CYCLES_PER_SECOND / 60.0 for e in edges]
    return minutes, rates["left"], rates["right"]


def swap_cycles(summary: dict[str, Any], swaps: Sequence[tuple[int | None, str]]
                ) -> list[tuple[int, str]]:
    """(cycle, team) of each swap: the first cycle the new opponent answered, i.e. the
    end of the first gap in the opponent's answers (the referee's ``right_gaps``) that
    ends at or after the cycle the swap was asked at and begins before the next swap
    was asked; the asked-at cycle itself (0 if unknown) when no such gap is there (a
    lockstep wait long enough to cover the new opponent's start leaves none)."""
    gaps = summary.get("misses", {}).get("right_gaps", [])
    asked = [0 if cycle is None else cycle for cycle, _ in swaps]
    out, used = [], 0
    for i, (_, team) in enumerate(swaps):
        until = asked[i + 1] if i + 1 < len(swaps) else math.inf
        k = next((k for k in range(used, len(gaps))
                  if gaps[k][1] >= asked[i] and gaps[k][0] < until), None)
        if k is None:
            out.append((asked[i], team))
        else:
            out.append((int(gaps[k][1]) + 1, team))
            used = k + 1
    return out


def plot_goal_rate(summary: dict[str, Any], path: Path, window_s: float = 30.0,
                   names: tuple[str, str] = ("left", "right"),
                   swaps: Sequence[tuple[int | None, str]] = ()) -> Path:
    """Write the goal rate over the match (both teams) as a PNG; matplotlib, Agg.

    ``swaps`` (the launcher's: asked-at cycle, new team) are marked where each new
    opponent took over, and the right side's label names every opponent in turn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    minutes, left, right = goal_rate_windows(summary, window_s)
    score = summary.get("score", [0, 0])
    marks = swap_cycles(summary, swaps)
    away = " → ".join([names[1], *(team for _, team in marks)])
    fig, ax = plt.subplots(figsize=(8, 4), dpi=100)
    try:
        for rates, name, side, goals in ((left, names[0], "left", score[0]),
                                         (right, away, "right", score[1])):
            ax.stairs(rates, minutes, linewidth=2,
                      label=f"{name} ({side}): {goals} goal{'' if goals == 1 else 's'}")
        for cycle, team in marks:
            x = cycle / CYCLES_PER_SECOND / 60
            ax.axvline(x, color="grey", linestyle="--", linewidth=1)
            ax.annotate(f" {team}", (x, 0.01), xycoords=("data", "axes fraction"),
                        va="bottom", fontsize=8, color="grey")  # the legend is at the top
        ax.set_xlabel("simulated time (minutes)")
        ax.set_ylabel(f"goals per 100 s (windows of {window_s:g} s)")
        ax.set_title(f"goal rate, seed {summary.get('seed')}, {summary.get('mode')}: "
                     f"{score[0]} - {score[1]} after {summary.get('cycles', 0)} cycles")
        ax.set_xlim(minutes[0], minutes[-1])
        ax.set_ylim(0, 1.3 * max([*left, *right, 1.0]))  # headroom for the legend
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", ncols=2)
        fig.tight_layout()
        tmp = path.with_name(path.stem + ".tmp.png")
        fig.savefig(tmp)
        tmp.replace(path)
    finally:
        plt.close(fig)
    return path
