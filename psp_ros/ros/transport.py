"""Which Fast DDS transport the psp_ros processes use (UDP on loopback, by default), the
Fast DDS profiles they load (fast loss recovery on the lockstep topics), and a check of
the ROS_DOMAIN_ID they will read.

Fast DDS's shared-memory transport does not recover well from a peer that dies without
cleaning up (a crashed or SIGKILLed node): a restarted reader may never be matched
again, or receive nothing (eProsima/Fast-DDS#2057, #5469). A respawned player would
then stall the lockstep match. UDP on loopback costs nothing measurable here
(``psp-ros bench distributed``: the same cycles per second within noise), so every
psp_ros process uses it unless the user has chosen: an existing
``FASTDDS_BUILTIN_TRANSPORTS`` is left alone. Peers on a full ROS 2 install (e.g.
``ros2 topic echo``) still talk to ours over UDP.

**Loss recovery.** Every lockstep topic is reliable (psp_ros/ros/qos.py), and a
Fast DDS reliable reader asks for a lost sample only when its writer's heartbeat
tells it what it has missed; until then it holds back every later sample of that
writer. The default heartbeat period is 3 s, so one lost datagram stalls the
lockstep for up to 3 s, and with a lockstep wait below that it is a miss: across two
network namespaces with 1 % of UDP datagrams dropped and a 1 s wait, 600 cycles had
99 misses at 40 cycles/s.
``config/dds/fastdds_profiles.xml`` gives the writers of the 13 lockstep topics a
20 ms heartbeat and no NACK response delay, and their readers no heartbeat response
delay, so a lost sample is repaired within some 20-40 ms and the match loses nothing
(docs/ros.md, "Several hosts", has the figures). ``use_default_transport`` points
``FASTDDS_DEFAULT_PROFILES_FILE`` at it unless the user has set that variable (their own
file then applies instead, and ours not at all), or ``ROS_AUTOMATIC_DISCOVERY_RANGE``
is ``LOCALHOST``. Every node process and the launcher call it before rclpy starts, and
the launcher passes its environment to its children.

Why not on localhost: with that range every node is on this host, where a lockstep
sample is not lost (at most one is in flight per topic, so no buffer overflows), and
the heartbeats are not free: with them the 13 idle nodes of ``psp-ros bench
distributed``'s transport ceiling took 9-19 % more CPU time for the same 2,000 cycles
(2 rounds, interleaved). The heartbeat timer runs while a reader has not acknowledged
a sample, which in lockstep is all the time.

How rmw_fastrtps (Kilted, 9.3) applies the file: when it creates a publisher or a
subscription it takes Fast DDS's default DataWriter/DataReader QoS, then the XML
profile named after the ROS topic (``/psp/world_state``) if there is one, then sets
the ROS QoS of the code over it (history, depth, reliability, durability, deadline,
lifespan, liveliness). The profiles set only the ``<times>`` that ROS QoS has no word
for, so the code's QoS still decides everything else. With
``RMW_FASTRTPS_USE_QOS_FROM_XML=1`` rmw_fastrtps would also leave the publish mode and
memory policy to the XML; psp_ros never sets it.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, MutableMapping
from pathlib import Path

from psp_ros.ros.topics import NAMESPACE

TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"
DEFAULT_TRANSPORTS = "UDPv4"
PROFILES_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"
PROFILES_NAME = "fastdds_profiles.xml"  # in config/dds/
DOMAIN_ID_MAX = 232  # Fast DDS's port formula overflows above it (on the default ports)


def profiles_file(namespace: str = NAMESPACE) -> Path | None:
    """psp_ros's Fast DDS profiles (``config/dds/fastdds_profiles.xml``, of the source
    tree or of the installed share/psp_ros/), or None if it cannot be found.

    The profiles are named after the topics of the default namespace (``/psp/...``);
    for a match in another ``namespace`` this is a copy with the topics of that one,
    written once under the temporary folder.
    """
    from psp_ros.config import ConfigError, config_dir

    try:
        path = config_dir() / "dds" / PROFILES_NAME
    except ConfigError:
        return None
    if not path.is_file() or namespace == NAMESPACE:
        return path if path.is_file() else None
    text = path.read_text(encoding="utf-8").replace(
        f'profile_name="{NAMESPACE}/', f'profile_name="{namespace.rstrip("/")}/')
    folder = Path(tempfile.gettempdir()) / f"psp_ros-{os.getuid()}"
    copy = folder / f"fastdds_profiles{namespace.replace('/', '_')}.xml"
    try:
        if not copy.is_file() or copy.read_text(encoding="utf-8") != text:
            folder.mkdir(mode=0o700, exist_ok=True)
            partial = copy.with_suffix(f".{os.getpid()}.tmp")
            partial.write_text(text, encoding="utf-8")
            partial.replace(copy)  # whole or not at all, whoever reads it
    except OSError:
        return None  # a temporary folder we cannot write: Fast DDS's default timings
    return copy


def wants_profiles(env: Mapping[str, str]) -> bool:
    """Whether processes with ``env`` load psp_ros's Fast DDS profiles: unless discovery
    stays on this host (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``), where nothing is
    lost and the heartbeats would only cost CPU (the module's docstring)."""
    return env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").strip().upper() != "LOCALHOST"


def use_default_transport(env: MutableMapping[str, str] | None = None,
                          namespace: str = NAMESPACE) -> str:
    """Set the transport and (``wants_profiles``) the Fast DDS profiles file in ``env``
    (default: this process) unless they are set; the transport used. ``namespace``:
    the match's, whose topics the profiles name.

    Call it before the process's first rclpy context is initialised: Fast DDS reads
    the profiles file once, when rmw_fastrtps creates its first participant.
    """
    target = os.environ if env is None else env
    if PROFILES_ENV not in target and wants_profiles(target):
        path = profiles_file(namespace)
        if path is not None:
            target[PROFILES_ENV] = str(path)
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
