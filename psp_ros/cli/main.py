"""Entry point of the ``psp-ros`` command."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from psp_ros.args import OneLineParser
from psp_ros.config import ConfigError


class CommandParser(OneLineParser):
    """The parser of ``psp-ros`` and of each of its commands and verbs.

    argparse leaves the arguments a subcommand does not know to the top-level parser,
    whose usage (``psp-ros [-h] COMMAND ...``) says nothing of the subcommand's options:
    here the subcommand refuses them itself, with its own usage. A subcommand without a
    description gets its one-line help as one, so its ``--help`` says what it does.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.register("action", "parsers", _Subcommands)
        self.is_subcommand = False

    def parse_known_args(self, args: Sequence[str] | None = None,
                         namespace: argparse.Namespace | None = None
                         ) -> tuple[argparse.Namespace, list[str]]:
        namespace, extras = super().parse_known_args(args, namespace)
        if extras and self.is_subcommand:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return namespace, extras


class _Subcommands(argparse._SubParsersAction):
    def add_parser(self, name: str, **kwargs: Any) -> argparse.ArgumentParser:
        text = kwargs.get("help")
        if kwargs.get("description") is None and text:
            kwargs["description"] = text[:1].upper() + text[1:] + "."
        parser = super().add_parser(name, **kwargs)
        parser.is_subcommand = True
        return parser


def build_parser() -> argparse.ArgumentParser:
    from psp_ros.cli import (
        bag,
        bench,
        daemon,
        experiment,
        launch,
        match,
        monitor,
        param,
        plan_values,
        plans,
        team,
        topic,
    )

    parser = CommandParser(
        prog="psp-ros",
        description="Policy Search Planning on ROS 2: matches, plans, learning, tools.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (match, bench, plans, experiment, plan_values, launch, topic, param, team,
                   bag, daemon, monitor):
        module.register(sub)
    return parser


_ROS_COMMANDS = ("launch", "swap-opponent", "topic", "node", "param", "team", "daemon")


def uses_ros(args: argparse.Namespace) -> bool:
    """Whether the command joins a ROS graph (and so reads ROS_DOMAIN_ID)."""
    return (args.command in _ROS_COMMANDS
            or (args.command == "bag" and args.verb == "record")
            or getattr(args, "which", None) == "distributed"
            or getattr(args, "mode", None) == "distributed"
            or (args.command == "monitor" and getattr(args, "bag", None) is None))


_VERB_DESTS = ("verb", "plans_verb", "which")  # the subcommands' own subcommands


def command_words(args: argparse.Namespace) -> str:
    """``topic echo``, ``bench distributed``, ``match``: what error lines are prefixed by."""
    verb = next((getattr(args, d) for d in _VERB_DESTS if getattr(args, d, None)), None)
    return f"{args.command} {verb}" if verb else args.command


def main(argv: list[str] | None = None) -> int:
    try:
        code = _served(sys.argv[1:] if argv is None else argv)
        if code is not None:
            return code
        return _main(argv)
    except KeyboardInterrupt:  # Ctrl-C while the commands' modules were still importing
        print("psp-ros: interrupted", file=sys.stderr)
        return 130


def _served(argv: list[str]) -> int | None:
    """A verb the graph daemon answers, parsed by a parser of the served verbs alone (a
    usage error is refused here, as by the full parser) and run by the daemon: its exit
    code; None when the full path is to answer (another command, or no daemon)."""
    from psp_ros.cli import daemon

    if not daemon.may_serve(argv):
        return None
    from psp_ros.cli import param, topic
    from psp_ros.ros.transport import domain_id_problem

    parser = CommandParser(prog="psp-ros")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    topic.register(sub)
    param.register(sub)
    args = parser.parse_args(argv)
    if not daemon.served(args) or domain_id_problem() is not None:
        return None  # (the full path says what is wrong with the domain)
    return daemon.run_served(argv)


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    name = command_words(args)
    if uses_ros(args):
        from psp_ros.ros.transport import domain_id_problem

        problem = domain_id_problem()
        if problem:
            print(f"psp-ros {name}: error: {problem}", file=sys.stderr)
            return 2
        from psp_ros.cli import daemon

        if daemon.served(args):  # the graph daemon answers at once from its warm graph
            code = daemon.run_served(sys.argv[1:] if argv is None else argv)
            if code is not None:
                return code
    from psp_ros.cli import topic

    topic.defer_teardown()
    code = 1
    try:
        code = _run(args, name)
        return code
    finally:
        topic.close_graphs(code)


def _run(args: argparse.Namespace, name: str) -> int:
    """The command's function, its user errors as one line with exit code 2."""
    try:
        return int(args.func(args) or 0)
    except (ConfigError, ValueError) as exc:
        print(f"psp-ros {name}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"psp-ros {name}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (e.g. `psp-ros plans show F | head`): not an error.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        if exc.filename is None and not isinstance(exc, FileNotFoundError):
            raise
        print(f"psp-ros {name}: error: {os_error_text(exc)}", file=sys.stderr)
        return 2


def os_error_text(exc: OSError) -> str:
    """A file error without its errno: ``PATH: no folder 'DIR' (...)``, ``PATH: permission
    denied``; an error the project raised itself keeps its message."""
    if exc.filename is None:
        return str(exc)
    path = Path(os.fsdecode(exc.filename))
    if isinstance(exc, FileNotFoundError) and not path.parent.is_dir():
        return f"{path}: no folder {str(path.parent)!r} (check the path, or create the folder)"
    reason = (exc.strerror or str(exc)).lower()
    return f"{path}: {reason}"


if __name__ == "__main__":
    sys.exit(main())
