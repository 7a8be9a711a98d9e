"""Several player nodes in one process (``--players-per-process 11``): each its own Node.

    python -m psp_ros.ros.players_node --unums 1-11 --ros-args -p team:=non-planning -p seed:=1

The ``--unums`` list (``1-11``, ``1,2,5``) is read before ``--ros-args``; every other
parameter comes from the ROS arguments and applies to all the nodes. Each node builds
its own brain (its own team copy and learner), as separate processes do. They share
one executor and, unless ``--no-fan-out``, one world-state subscription: a
``StateFanOut`` on the first node receives and decodes each world state once and
hands it to every node (11 subscriptions of the same bytes cost the process, and the
referee, far more than the brains do; see docs/performance.md). Unless ``--no-send-together``,
the nodes' commands leave together once all have answered the cycle (each on its own
node's topic; see ``StateFanOut``).
"""

from __future__ import annotations

if __name__ == "__main__":  # before the imports below: a stop while they run is quiet
    from psp_ros.ros.boot import quiet_early_stops

    quiet_early_stops()

import argparse
import sys

from psp_ros.ros.node_params import params_help
from psp_ros.ros.player_node import PARAMS, PlayerNode
from psp_ros.ros.runtime import StateFanOut, node_name_remap, node_parser, run_node_program
from psp_ros.sim.state import UNUMS


def parse_unums(text: str) -> list[int]:
    """``"1-11"`` or ``"1,3,5"`` (or a mix) as a list of distinct uniform numbers 1..11."""
    unums: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part:
                lo, hi = (int(v) for v in part.split("-", 1))
                unums.extend(range(lo, hi + 1))
            elif part:
                unums.append(int(part))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected uniform numbers like 1-11, got {text!r}")\
            from None
    if not unums or any(u not in UNUMS for u in unums) or len(set(unums)) != len(unums):
        raise argparse.ArgumentTypeError(f"expected distinct uniform numbers "
                                         f"{UNUMS[0]}..{UNUMS[-1]}, got {text!r}")
    return unums


def main(args: list[str] | None = None) -> int:
    parser = node_parser(
        "psp-ros-players", __doc__.splitlines()[0],
        params_help(PARAMS, "config/nodes/player.yaml") + "\n(for every node; --unums "
        "sets each one's unum)")
    parser.add_argument("--unums", type=parse_unums, default=list(UNUMS),
                        help="the players this process runs, e.g. 1-11 or 2,5,9 "
                             "(default: all 11)")
    parser.add_argument("--fan-out", action=argparse.BooleanOptionalAction, default=True,
                        help="one world-state subscription for all the nodes (default)")
    parser.add_argument("--send-together", action=argparse.BooleanOptionalAction,
                        default=True, help="with --fan-out, publish the nodes' commands "
                        "once all have answered the cycle (default)")

    def check(opts: argparse.Namespace, argv: list[str]) -> str | None:
        rename = node_name_remap(argv)
        if rename is not None and len(opts.unums) > 1:
            return (f"-r {rename} would give all {len(opts.unums)} player nodes the same "
                    f"name; rename one with -r player_N:__node:=NAME, or run the renamed "
                    f"player alone (psp-ros-player)")
        return None

    return run_node_program(parser, lambda opts: build_players(
        opts.unums, opts.fan_out, opts.send_together), args, check)


def build_players(unums: list[int], fan_out: bool = True,
                  send_together: bool = True) -> list[PlayerNode]:
    """One PlayerNode per uniform number; with ``fan_out``, fed by one StateFanOut
    (which, with ``send_together``, publishes their commands once all have answered)."""
    nodes = [PlayerNode(unum=u, subscribe=not fan_out) for u in unums]
    if fan_out:
        StateFanOut(nodes[0], nodes, send_together=send_together)
    return nodes


if __name__ == "__main__":
    sys.exit(main())
