"""How long a new participant takes to see a running match (docs/ros.md, the launcher's look).

    python discovery_probe.py

Prints the seconds until it sees /psp/referee; run it a few times while a match runs in
the same ROS_DOMAIN_ID.
"""
import os
import time

import rclpy

from psp_ros.ros.transport import use_default_transport

use_default_transport()
ctx = rclpy.Context()
rclpy.init(context=ctx)
t0 = time.monotonic()
node = rclpy.create_node(f"probe{os.getpid()}", context=ctx, start_parameter_services=False,
                         enable_rosout=False)
while time.monotonic() - t0 < 10:
    if any(n == "referee" for n, ns in node.get_node_names_and_namespaces()):
        print(round(time.monotonic() - t0, 3))
        break
    time.sleep(0.02)
else:
    print("not seen within 10 s")
