"""Entry point of the ``psp-ros`` command."""

from __future__ import annotations

import argparse
import os
import sys

from psp_ros.config import ConfigError


def build_parser() -> argparse.ArgumentParser:
    from psp_ros.cli import bench, experiment, launch, match, plan_values, team, topic
    from psp_ros.plans import cli as plans

    parser = argparse.ArgumentParser(
        prog="psp-ros",
        description="Policy Search Planning on ROS 2: matches, plans, learning, tools.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (match, bench, plans, experiment, plan_values, launch, topic, team):
        module.register(sub)
    return parser


_ROS_COMMANDS = ("launch", "swap-opponent", "topic", "node", "team")


def uses_ros(args: argparse.Namespace) -> bool:
    """Whether the command joins a ROS graph (and so reads ROS_DOMAIN_ID)."""
    return (args.command in _ROS_COMMANDS
            or getattr(args, "which", None) == "distributed"
            or getattr(args, "mode", None) == "distributed")


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if uses_ros(args):
        from psp_ros.ros.transport import domain_id_problem

        problem = domain_id_problem()
        if problem:
            print(f"psp-ros {args.command}: error: {problem}", file=sys.stderr)
            return 2
    try:
        return int(args.func(args) or 0)
    except (ConfigError, ValueError, FileNotFoundError) as exc:
        print(f"psp-ros {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"psp-ros {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (e.g. `psp-ros plans show F | head`): not an error.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
