"""Which Fast DDS transport the psp_ros processes use (UDP on loopback, by default), and
a check of the ROS_DOMAIN_ID they will read.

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
from collections.abc import Mapping, MutableMapping

TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"
DEFAULT_TRANSPORTS = "UDPv4"
DOMAIN_ID_MAX = 232  # Fast DDS's port formula overflows above it (on the default ports)


def use_default_transport(env: MutableMapping[str, str] | None = None) -> str:
    """Set the transport in ``env`` (default: this process) unless set; the value used.

    Call it before the process's first rclpy context is initialised.
    """
    target = os.environ if env is None else env
    return target.setdefault(TRANSPORTS_ENV, DEFAULT_TRANSPORTS)


def domain_shown(env: Mapping[str, str] | None = None) -> str:
    """``ROS_DOMAIN_ID`` of ``env`` (default: this process's) as messages show it."""
    return (os.environ if env is None else env).get("ROS_DOMAIN_ID", "0 (unset)")


def domain_id_problem(env: Mapping[str, str] | None = None) -> str | None:
    """What is wrong with ``ROS_DOMAIN_ID`` in ``env`` (default: this process's), or None.

    rcl refuses a non-integer with a traceback, and Fast DDS a domain above 232 with
    coloured port errors on the terminal; this says it in one line, with the fix.
    """
    value = (os.environ if env is None else env).get("ROS_DOMAIN_ID", "").strip()
    if not value:
        return None
    if not value.isdigit() or int(value) > DOMAIN_ID_MAX:
        return (f"ROS_DOMAIN_ID={value!r} is not a domain: use an integer in "
                f"0..{DOMAIN_ID_MAX} (e.g. export ROS_DOMAIN_ID=42), or unset it for 0")
    return None
