"""``psp-ros team status``: do the 11 player learners of the running match agree?

Subscribes to ``/psp/left/player_N/psp_status`` (``NS/left/...`` with ``--namespace
NS``; PlanStatus, transient local: a late subscriber gets each player's last status at
once), waits until every player has
reported and a decision index common to all is known (bounded by ``--timeout``),
then prints one row per player (decision index, plan, stage, theta, digest) and a
last line saying whether all agree: the same decision index and the same learner
digest. Exit 0 if they agree, 1 if they do not, if some never reported, or if no
status arrived at all (the exit codes of every verb: docs/ros.md, Inspector).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Mapping

from psp_ros.args import positive_float
from psp_ros.cli.topic import add_namespace_option
from psp_ros.ros.status import (
    ALL_UNUMS,
    Agreement,
    PlayerStatus,
    StatusBoard,
    short,
    theta_text,
)
from psp_ros.ros.topics import NAMESPACE

DEFAULT_TIMEOUT = 10.0
_SETTLE_S = 1.0  # after all have reported: time to let one decision's 11 messages land
_POLL_S = 0.05


def register(sub: argparse._SubParsersAction) -> None:
    t = sub.add_parser("team", help="the home team's learners on the live graph (status)")
    verbs = t.add_subparsers(dest="verb", required=True, metavar="{status}")
    p = verbs.add_parser(
        "status", help="each player's decision index, plan, theta and digest; do they agree?",
        description="Read every player's PlanStatus and check that the 11 learners agree "
                    "(same decision index and digest). Exit 0 if they agree, 1 if not "
                    "or if no status arrived.")
    p.add_argument("--timeout", type=positive_float, default=DEFAULT_TIMEOUT,
                   help=f"seconds to wait for the statuses once on the graph (default "
                        f"{DEFAULT_TIMEOUT:g}; joining the graph and leaving it add a "
                        f"second or two)")
    add_namespace_option(p)
    p.set_defaults(func=team_status)


def collect(timeout: float, unums: tuple[int, ...] = ALL_UNUMS,
            namespace: str = NAMESPACE) -> tuple[StatusBoard, list[str]]:
    """Listen to the PlanStatus of the players of the match in ``namespace`` for at most
    ``timeout`` s; the board heard, and the nodes on the graph at the end."""
    from psp_ros_msgs.msg import PlanStatus
    from rclpy.task import Future

    from psp_ros.cli.topic import graph, node_names
    from psp_ros.ros import qos, topics

    board = StatusBoard(unums)
    with graph(0.0, namespace=namespace) as g:
        for u in unums:
            g.node.create_subscription(PlanStatus, topics.player_status(u),
                                       lambda m: board.add(PlayerStatus.from_msg(m)),
                                       qos.STATUS_SUB_QOS)
        done: Future = Future()
        deadline = time.monotonic() + timeout
        all_at: list[float] = []

        def check() -> None:
            if done.done():
                return
            now = time.monotonic()
            if len(board.reported()) == len(unums):
                if not all_at:
                    all_at.append(now)
                # A consistent snapshot (all at one decision), or they truly differ.
                if board.common_index() is not None or now - all_at[0] >= _SETTLE_S:
                    done.set_result(True)
            if now >= deadline:
                done.set_result(False)

        g.node.create_timer(_POLL_S, check)
        g.spin_until(done, timeout + 1.0)
        running = node_names(g.node)
    return board, running


def format_table(statuses: Mapping[int, PlayerStatus], agreement: Agreement) -> str:
    rows = [("unum", "decision", "plan", "stage", "theta", "digest")]
    for u in agreement.expected:
        s = statuses.get(u)
        if s is None:
            rows.append((str(u), "-", "(no status)", "-", "-", "-"))
            continue
        mark = " *" if u in agreement.differ else ""
        rows.append((str(u), str(s.decision_index), s.plan_name or "(none)",
                     str(s.stage) if s.stage >= 0 else "-",
                     theta_text(s.theta), short(s.digest) + mark))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    right = {0, 1, 3}
    lines = []
    for r in rows:
        cells = [c.rjust(w) if i in right else c.ljust(w)
                 for i, (c, w) in enumerate(zip(r, widths, strict=True))]
        lines.append("  ".join(cells).rstrip())
    return "\n".join(lines)


def team_status(args: argparse.Namespace) -> int:
    from psp_ros.cli.topic import graph_advice, match_namespace, matches_text
    from psp_ros.ros import topics

    ns = match_namespace(args)
    board, running = collect(args.timeout, namespace=ns)
    if board.latest is None:
        advice = graph_advice("a match is running (psp-ros launch) with a planning home "
                              "team (home: psp, or psp-ros launch --home psp)")
        where = topics.qualified(topics.player_status(1), ns).replace("_1/", "_N/")
        print(f"psp-ros team status: error: no PlanStatus on {where} within "
              f"{args.timeout:g} s.{matches_text(running, ns)} {advice}", file=sys.stderr)
        return 1
    statuses = board.snapshot()
    agreement = Agreement(board.expected, statuses)
    print(format_table(statuses, agreement))
    print(agreement.text())
    return 0 if agreement.agree else 1
