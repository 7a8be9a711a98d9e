"""Topic and node names of the psp_ros graph, in one place (the contract is msg_schemas/).

Every node of a match lives in the match's namespace, ``/psp`` unless the match is
launched with ``--namespace`` (or a node started with ``--ros-args -r __ns:=/m2``), and
its topic names are relative to it: ``world_state`` is ``/psp/world_state`` in the
default match and ``/m2/world_state`` in a match under ``/m2``. Two matches in two
namespaces share a ROS domain without hearing each other. The tables give the names of
the default match.

| topic | type | publisher | rate |
|---|---|---|---|
| ``/psp/world_state`` | psp_ros_msgs/WorldState (``reward`` is a field) | referee | every cycle |
| ``/clock`` | rosgraph_msgs/Clock (simulated time, 0.1 s per cycle) | referee | every cycle |
| ``/psp/left/player_N/command`` | psp_ros_msgs/PlayerCommand | player N (1..11) | every cycle |
| ``/psp/left/player_N/psp_status`` | psp_ros_msgs/PlanStatus | player N (PSP) | per decision |
| ``/psp/right/command`` | psp_ros_msgs/TeamCommand | opponent | every cycle |
| ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | referee | 1 Hz |
| ``/psp/markers`` | visualization_msgs/MarkerArray | referee | 10 Hz, while subscribed |
| ``/psp/launcher/swap`` | std_msgs/String (a team name) | ``psp-ros swap-opponent`` | on demand |
| ``/psp/launcher/swap_result`` | std_msgs/String (``ok NAME``/``error:``) | launcher | on demand |
| ``/psp/recorder/startup`` | std_msgs/String (its cycle 0) | bag recorder | before kick-off |
| ``/psp/launcher/opponent`` | std_msgs/String (node name, or empty) | launcher | per swap |

| service | type | server | used by |
|---|---|---|---|
| ``/psp/referee/history`` | psp_ros_msgs/History (past world states) | referee | restarted nodes |

``/clock`` and ``/diagnostics`` keep the absolute names ROS tools listen on. A match in
another namespace publishes its clock on ``NS/clock`` instead (``clock_topic``: the
launcher remaps the referee's), so two matches' clocks never mix; every match's
referee reports on ``/diagnostics`` under its own fully qualified name.
"""

from __future__ import annotations

import re

NAMESPACE = "/psp"  # the default match's namespace
WORLD_STATE = "world_state"
# What a second publisher of the world state does, and the fix (the referee's log and the
# launcher's warning end with it).
RIVAL_WORLD_STATE = ("the players ignore it and follow this match's referee only; stop "
                     "it, or replay into another ROS_DOMAIN_ID or namespace")
CLOCK = "/clock"
RIGHT_COMMAND = "right/command"
DIAGNOSTICS = "/diagnostics"
MARKERS = "markers"
SWAP_REQUEST = "launcher/swap"
SWAP_RESULT = "launcher/swap_result"
HISTORY_SERVICE = "referee/history"
# Which node's commands drive the right team, since the last swap: its node name, or
# empty for an external opponent (the first node that publishes them). Latched.
OPPONENT_EXPECTED = "launcher/opponent"
EXTERNAL = "external"  # away: external: an opponent node the launcher does not start

REFEREE_NODE = "referee"
OPPONENT_NODE = "opponent"
LAUNCHER_NODE = "launcher"
# psp-ros bag record's hidden node is this and its pid. Until it has a world state past
# cycle 0 it says on RECORDER_STARTUP which of cycle 0's lockstep messages it has: a
# referee with wait_for_recorder kicks off once they are all there.
RECORDER_NODE = "_psp_ros_recorder"
RECORDER_STARTUP = "recorder/startup"


def recorder_node(pid: int) -> str:
    """The node name of the ``psp-ros bag record`` that runs as process ``pid``."""
    return f"{RECORDER_NODE}_{pid}"


def player_command(unum: int) -> str:
    """The command topic of the left team's player ``unum``."""
    return f"left/player_{unum}/command"


def player_status(unum: int) -> str:
    """The PlanStatus topic of the left team's player ``unum``."""
    return f"left/player_{unum}/psp_status"


def player_node(unum: int) -> str:
    return f"player_{unum}"


# rcl's rule for a namespace: ``/`` and tokens of letters, digits and ``_`` that do not
# start with a digit (rmw_validate_namespace); ``/`` alone is the root namespace.
_NAMESPACE_RE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+|/")


def check_namespace(text: str) -> str:
    """``text`` as a namespace (``m2`` is ``/m2``, a trailing ``/`` dropped); ValueError
    with what a namespace must be when ROS would refuse it."""
    given = text.strip()
    name = "/" + given.strip("/") if given.strip("/") else "/"
    if not given or not _NAMESPACE_RE.fullmatch(name) or "//" in given:
        raise ValueError(
            f"{text!r} is not a ROS namespace: use /NAME or /NAME/NAME..., each NAME "
            f"letters, digits and _ not starting with a digit (e.g. /m2; default "
            f"{NAMESPACE})")
    return name


def qualified(name: str, namespace: str = NAMESPACE) -> str:
    """The fully qualified name of topic or service ``name`` for the nodes of
    ``namespace`` (an absolute ``name`` stays as it is): what the graph shows."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def clock_topic(namespace: str = NAMESPACE) -> str:
    """Where the referee of a match in ``namespace`` publishes its clock: ``/clock``
    in the default namespace, ``NS/clock`` in another (two matches in one domain would
    otherwise interleave their simulated times on ``/clock``)."""
    return CLOCK if namespace == NAMESPACE else qualified("clock", namespace)


def diagnostic_name(referee_fqn: str) -> str:
    """The DiagnosticStatus name the referee ``referee_fqn`` reports under on
    ``/diagnostics`` (``psp_ros: /psp/referee``), which every match shares."""
    return f"psp_ros: {referee_fqn}"
