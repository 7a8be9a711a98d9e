"""The ``psp-ros`` command: match, bench, plans, and (with ROS) launch and topic tools."""
