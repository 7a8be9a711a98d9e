"""``psp-ros plans check|show``: the plan-language verbs of the command line.

``register(subparsers)`` adds the ``plans`` command to the main ``psp-ros`` parser;
each verb is a function of the parsed arguments returning the exit code (``func``
default). ``python -m psp_ros.cli.plans plans check DIR`` runs them standalone.
"""

from __future__ import annotations

import argparse
import sys

from psp_ros.args import user_path
from psp_ros.config import plural
from psp_ros.plans.errors import PlanError
from psp_ros.plans.loader import load_plan_file, load_pool, plan_files
from psp_ros.plans.printer import describe_plan


def check_command(args: argparse.Namespace) -> int:
    """Check plan files/directories as one pool; print every error, one per line."""
    files, errors = [], []
    for path in args.paths:
        try:
            files.extend(f for f in plan_files(user_path(path)) if f not in files)
        except PlanError as exc:
            errors.extend(exc.errors)
    n_plans = 0
    if files:
        try:
            n_plans = len(load_pool(files))
        except PlanError as exc:
            errors.extend(exc.errors)
    for err in errors:
        print(err)
    if errors:
        print(f"failed: {plural(len(errors), 'error')} in {plural(len(files), 'file')} checked",
              file=sys.stderr)
        return 1
    print(f"ok: {plural(n_plans, 'plan')} in {plural(len(files), 'file')}")
    return 0


def show_command(args: argparse.Namespace) -> int:
    """Print the plans of one file readably (roles with mapping, stages, actions)."""
    try:
        plans = load_plan_file(user_path(args.file))
    except PlanError as exc:
        for err in exc.errors:
            print(err)
        return 1
    print("\n\n".join(describe_plan(p) for p in plans))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plans check FILE_OR_DIR...`` and ``plans show FILE`` to ``subparsers``."""
    plans = subparsers.add_parser(
        "plans", help="check and show plan files (docs/plan-language.md)",
        description="Work with plan files written in the PSP plan language.",
    )
    verbs = plans.add_subparsers(dest="plans_verb", metavar="VERB", required=True)
    check = verbs.add_parser(
        "check", help="parse and check plan files; exit 1 if any is bad",
        description="Load the files (a directory means its *.plan files and the pools "
                    "its pool.yaml includes) as one pool and print each error as "
                    "file:line:column: message. Paths are found "
                    "from the working directory, else under config/ (plans/pool30).",
    )
    check.add_argument("paths", nargs="+", metavar="FILE_OR_DIR")
    check.set_defaults(func=check_command)
    show = verbs.add_parser("show", help="print the plans of a file readably")
    show.add_argument("file", metavar="FILE")
    show.set_defaults(func=show_command)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="psp-ros")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
