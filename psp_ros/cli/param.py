"""``psp-ros param list|get|describe|dump|set``: a running node's parameters, no ros2cli.

Each call joins the graph as ``psp-ros topic`` does (a hidden node, ``--spin-time`` s of
discovery) and asks the node through the standard parameter services
(``rcl_interfaces``, with rclpy's ``AsyncParameterClient``), so it works on any ROS 2
node, and prints what ``ros2 param`` prints: ``list`` the names, ``get`` "Integer value
is: 3", ``describe`` the descriptor, ``dump`` a params file (``--ros-args --params-file``
reads it back). The match's nodes read their parameters once, at start-up, and declare
every one read-only, so ``set`` on them reports the node's refusal (exit 1).

A node name without a leading ``/`` is looked up in the match's namespace (``referee``
is ``/psp/referee``) when it is not a node of the root namespace; with ``--namespace
NS``, in NS (``NS/referee``), and ``param list`` without a node lists NS's nodes.
"""

from __future__ import annotations

import argparse
import difflib
import sys
import time
from collections.abc import Callable
from typing import Any

import yaml

from psp_ros.args import nonneg_float, positive_float
from psp_ros.cli.topic import (
    DEFAULT_SPIN_TIME,
    Graph,
    GraphError,
    TimeoutGiven,
    add_namespace_option,
    add_no_daemon_option,
    find_node,
    graph,
    is_hidden,
    node_names,
    under,
)

DEFAULT_TIMEOUT = 10.0
_VERBS = "{list,get,describe,dump,set}"
_TYPE_NAMES = {1: "boolean", 2: "integer", 3: "double", 4: "string", 5: "byte array",
               6: "boolean array", 7: "integer array", 8: "double array", 9: "string array"}
_GET_WORDS = {1: "Boolean value is", 2: "Integer value is", 3: "Double value is",
              4: "String value is", 5: "Byte values are", 6: "Boolean values are",
              7: "Integer values are", 8: "Double values are", 9: "String values are"}


def register(sub: argparse._SubParsersAction) -> None:
    t = sub.add_parser("param", help="a running node's parameters (list, get, describe, "
                                     "dump, set)")
    verbs = t.add_subparsers(dest="verb", required=True, metavar=_VERBS)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--spin-time", type=nonneg_float, default=DEFAULT_SPIN_TIME,
                       help="seconds of discovery before asking (default 1)")
        p.add_argument("--timeout", type=positive_float, default=DEFAULT_TIMEOUT,
                       action=TimeoutGiven,
                       help="wait at most S seconds for the node's parameter services and "
                            f"for its answers, in all (default {DEFAULT_TIMEOUT:g})")
        add_namespace_option(p)
        add_no_daemon_option(p)

    p = verbs.add_parser("list", help="the parameter names of a node (of every node, "
                                      "without NODE)")
    p.add_argument("node", nargs="?", default=None)
    p.add_argument("-t", "--param-type", action="store_true", help="show each one's type")
    common(p)
    p.set_defaults(func=param_list)

    p = verbs.add_parser("get", help="a parameter's value")
    p.add_argument("node")
    p.add_argument("name")
    p.add_argument("--hide-type", action="store_true", help="the value alone")
    common(p)
    p.set_defaults(func=param_get)

    p = verbs.add_parser("describe", help="a parameter's type, description and constraints")
    p.add_argument("node")
    p.add_argument("names", nargs="+", metavar="name")
    common(p)
    p.set_defaults(func=param_describe)

    p = verbs.add_parser("dump", help="every parameter of a node, as a params file (YAML)")
    p.add_argument("node")
    common(p)
    p.set_defaults(func=param_dump)

    p = verbs.add_parser("set", help="set a parameter (the match's nodes refuse: read-only)")
    p.add_argument("node")
    p.add_argument("name")
    p.add_argument("value", help="a YAML value, as ros2 param set takes it (3, 1.5, true, "
                                 "text, [1, 2])")
    common(p)
    p.set_defaults(func=param_set)


class _Client:
    """Parameter requests to one node, all of them within ``timeout`` s (from
    ``deadline`` on, if given: the verb's own, which finding the node counts against)."""

    def __init__(self, g: Graph, node: str, timeout: float,
                 deadline: float | None = None) -> None:
        self.g, self.node, self.timeout = g, node, timeout
        self.deadline = time.monotonic() + timeout if deadline is None else deadline
        self.client = g.param_client(node)
        if not self.client.wait_for_services(timeout_sec=self.left()):
            raise GraphError(f"node {node} does not answer parameter requests (its "
                             f"parameter services were not found within {timeout:g} s)")

    def left(self) -> float:
        return max(0.0, self.deadline - time.monotonic())

    def call(self, future: Any, what: str) -> Any:
        if not self.g.spin_until(future, self.left()) or future.result() is None:
            raise GraphError(f"node {self.node} did not answer the {what} request within "
                             f"--timeout {self.timeout:g} s")
        return future.result()

    def names(self) -> list[str]:
        return sorted(self.call(self.client.list_parameters(), "list").result.names)

    def values(self, names: list[str]) -> list[Any]:
        return list(self.call(self.client.get_parameters(names), "get").values)

    def descriptors(self, names: list[str]) -> list[Any]:
        return list(self.call(self.client.describe_parameters(names), "describe")
                    .descriptors)

    def known(self, name: str) -> None:
        """GraphError unless the node has a parameter ``name``."""
        names = self.names()
        if name not in names:
            close = difflib.get_close_matches(name, names, n=3, cutoff=0.6)
            hint = f" Did you mean {' or '.join(close)}?" if close else ""
            raise GraphError(f"node {self.node} has no parameter {name!r}.{hint} "
                             f"(psp-ros param list {self.node} lists them)")


def _python(value: Any) -> Any:
    from rclpy.parameter import parameter_value_to_python

    v = parameter_value_to_python(value)
    return list(v) if not isinstance(v, (bool, int, float, str, type(None))) else v


def _run(args: argparse.Namespace, body: Callable[[Graph], int]) -> int:
    # Every node: the graph must have settled. One node: it is enough that it was found.
    settle = f"param {args.verb}" if getattr(args, "node", "") is None else ""
    with graph(args.spin_time, settle=settle) as g:
        try:
            return body(g)
        except GraphError as exc:
            print(f"psp-ros param {args.verb}: error: {exc}", file=sys.stderr)
            return 1


def _run_on_node(args: argparse.Namespace, body: Callable[[_Client], int]) -> int:
    """``_run`` for a verb about one node (``args.node``): ``body`` gets its client."""
    def on_graph(g: Graph) -> int:
        deadline = time.monotonic() + args.timeout  # the node found and answering
        fq = find_node(g, args.node, args.timeout, args.namespace,
                       getattr(args, "timeout_given", False))
        return body(_Client(g, fq, args.timeout, deadline))

    return _run(args, on_graph)


def param_list(args: argparse.Namespace) -> int:
    def body(g: Graph) -> int:
        if args.node is not None:
            nodes = [find_node(g, args.node, args.timeout, args.namespace,
                               getattr(args, "timeout_given", False))]
        else:
            nodes = [n for n in node_names(g.node)
                     if not is_hidden(n) and under(n, args.namespace)]
        for fq in nodes:
            try:
                client = _Client(g, fq, args.timeout)
            except GraphError as exc:
                if args.node is not None:
                    raise
                print(f"psp-ros param list: warning: {exc}", file=sys.stderr)
                continue
            names = client.names()
            types = [v.type for v in client.values(names)] if args.param_type else []
            if args.node is None:
                print(f"{fq}:")
            for i, name in enumerate(names):
                kind = f" (type: {_TYPE_NAMES.get(types[i], 'not set')})" if types else ""
                print(f"  {name}{kind}")
        return 0

    return _run(args, body)


def param_get(args: argparse.Namespace) -> int:
    def body(client: _Client) -> int:
        client.known(args.name)
        (value,) = client.values([args.name])
        if value.type not in _GET_WORDS:
            raise GraphError(f"parameter {args.name!r} of {client.node} is not set")
        shown = _python(value)
        if isinstance(shown, bool):
            shown = str(shown)
        print(shown if args.hide_type else f"{_GET_WORDS[value.type]}: {shown}")
        return 0

    return _run_on_node(args, body)


def describe_text(name: str, d: Any) -> str:
    """``ros2 param describe``'s text for descriptor ``d`` of parameter ``name``."""
    lines = [f"Parameter name: {name}", f"  Type: {_TYPE_NAMES.get(d.type, 'not set')}"]
    if d.description:
        lines.append(f"  Description: {d.description}")
    lines.append("  Constraints:")
    if d.read_only:
        lines.append("    Read only: true")
    for r in [*d.integer_range, *d.floating_point_range]:
        lines += [f"    Min value: {r.from_value}", f"    Max value: {r.to_value}"]
        if r.step:
            lines.append(f"    Step: {r.step}")
    if d.additional_constraints:
        lines.append(f"    Additional constraints: {d.additional_constraints}")
    return "\n".join(lines)


def param_describe(args: argparse.Namespace) -> int:
    def body(client: _Client) -> int:
        for name in args.names:
            client.known(name)
        for name, d in zip(args.names, client.descriptors(args.names), strict=True):
            print(describe_text(name, d))
        return 0

    return _run_on_node(args, body)


def dump_yaml(node: str, values: dict[str, Any]) -> str:
    """A params file of ``values`` for ``node``: dotted names nested, as ros2 param dump
    writes them."""
    tree: dict[str, Any] = {}
    for name in sorted(values):
        *parents, leaf = name.split(".")
        level = tree
        for part in parents:
            level = level.setdefault(part, {})
        level[leaf] = values[name]
    return yaml.safe_dump({node: {"ros__parameters": tree}}, sort_keys=False,
                          default_flow_style=False)


def param_dump(args: argparse.Namespace) -> int:
    def body(client: _Client) -> int:
        names = client.names()
        values = {n: _python(v) for n, v in zip(names, client.values(names), strict=True)
                  if v.type in _GET_WORDS}
        sys.stdout.write(dump_yaml(client.node, values))
        return 0

    return _run_on_node(args, body)


def param_set(args: argparse.Namespace) -> int:
    from rclpy.parameter import Parameter

    try:
        value = yaml.safe_load(args.value)
    except yaml.YAMLError:
        value = args.value  # not YAML: the words as a string, as ros2 param set takes it
    if value is None:
        value = args.value

    def body(client: _Client) -> int:
        client.known(args.name)
        try:
            param = Parameter(args.name, value=value)
        except TypeError as exc:
            raise GraphError(f"{args.value!r} is not a parameter value: {exc}") from None
        (result,) = client.call(client.client.set_parameters([param]), "set").results
        if not result.successful:
            print(f"Setting parameter failed: {result.reason or 'refused by the node'}",
                  file=sys.stderr)
            return 1
        print("Set parameter successful")
        return 0

    return _run_on_node(args, body)
