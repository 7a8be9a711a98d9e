"""Makes test/'s shared helper modules (ros_domains) importable from every sub-folder,
and gives in-process rclpy tests an initialised context in their own ROS domain."""

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture
def context(ros_env: dict[str, str]) -> Iterator[object]:
    """An initialised ``rclpy.Context`` in this test's private domain (``ros_env``, from
    the sub-folder's conftest), shut down afterwards."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)
