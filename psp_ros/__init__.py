"""psp_ros: Policy Search Planning for multi-agent cooperation on ROS 2."""

__version__ = "0.1.0"
