"""What ``ros2 param set`` does, against a running node, as a child process.

    python param_peer.py NODE NAME VALUE_YAML [--timeout S]

Waits for NODE's parameter services, sets NAME to VALUE (a YAML scalar), reads NAME
back, and prints one JSON object: {"successful", "reason", "value"}. Exits 2 if the
services do not come up within --timeout seconds.
"""

from __future__ import annotations

import argparse
import json
import sys

import rclpy
import yaml
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("node")
    parser.add_argument("name")
    parser.add_argument("value")
    parser.add_argument("--timeout", type=float, default=20.0)
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node("param_peer")
    try:
        client = AsyncParameterClient(node, args.node)
        if not client.wait_for_services(timeout_sec=args.timeout):
            print(f"no parameter services of {args.node}", file=sys.stderr)
            return 2
        future = client.set_parameters([Parameter(args.name, value=yaml.safe_load(args.value))])
        rclpy.spin_until_future_complete(node, future, timeout_sec=args.timeout)
        if not future.done():
            print(f"no answer to set_parameters within {args.timeout} s", file=sys.stderr)
            return 2
        result = future.result().results[0]
        future = client.get_parameters([args.name])
        rclpy.spin_until_future_complete(node, future, timeout_sec=args.timeout)
        if not future.done():
            print(f"no answer to get_parameters within {args.timeout} s", file=sys.stderr)
            return 2
        value = future.result().values[0]
        print(json.dumps({"successful": result.successful, "reason": result.reason,
                          "value": parameter_value_to_python(value)}))
        return 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
