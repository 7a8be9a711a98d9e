"""Which Fast DDS transport the psp_ros processes use: UDP on loopback, by default.

Fast DDS's shared-memory transport does not recover well from a peer that dies without
cleaning up (a crashed or SIGKILLed node): a restarted reader may never be matched
again, or receive nothing (eProsima/Fast-DDS#2057, #5469). A respawned player would
then stall the lockstep match. UDP on loopback costs nothing measurable here
(``psp-ros bench distributed``: the same cycles per second within noise), so every
psp_ros process uses it unless the user has chosen: an existing
``FASTDDS_BUILTIN_TRANSPORTS`` is left alone. Peers on a full ROS 2 install (e.g.
``ros2 topic echo``) still talk to ours over UDP.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"
DEFAULT_TRANSPORTS = "UDPv4"


def use_default_transport(env: MutableMapping[str, str] | None = None) -> str:
    """Set the transport in ``env`` (default: this process) unless set; the value used.

    Call it before the process's first rclpy context is initialised.
    """
    target = os.environ if env is None else env
    return target.setdefault(TRANSPORTS_ENV, DEFAULT_TRANSPORTS)
