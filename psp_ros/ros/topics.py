"""Topic and node names of the psp_ros graph, in one place (the contract is msg_schemas/).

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
"""

from __future__ import annotations

NAMESPACE = "/psp"
WORLD_STATE = "/psp/world_state"
# What a second publisher of the world state does, and the fix (the referee's log and the
# launcher's warning end with it).
RIVAL_WORLD_STATE = ("the players ignore it and follow this match's referee only; stop "
                     "it, or replay into another ROS_DOMAIN_ID")
CLOCK = "/clock"
RIGHT_COMMAND = "/psp/right/command"
DIAGNOSTICS = "/diagnostics"
MARKERS = "/psp/markers"
SWAP_REQUEST = "/psp/launcher/swap"
SWAP_RESULT = "/psp/launcher/swap_result"
HISTORY_SERVICE = "/psp/referee/history"
# Which node's commands drive the right team, since the last swap: its node name, or
# empty for an external opponent (the first node that publishes them). Latched.
OPPONENT_EXPECTED = "/psp/launcher/opponent"
EXTERNAL = "external"  # away: external: an opponent node the launcher does not start

REFEREE_NODE = "referee"
OPPONENT_NODE = "opponent"
LAUNCHER_NODE = "launcher"
# psp-ros bag record's hidden node is this and its pid. Until it has a world state past
# cycle 0 it says on RECORDER_STARTUP which of cycle 0's lockstep messages it has: a
# referee with wait_for_recorder kicks off once they are all there.
RECORDER_NODE = "_psp_ros_recorder"
RECORDER_STARTUP = "/psp/recorder/startup"


def recorder_node(pid: int) -> str:
    """The node name of the ``psp-ros bag record`` that runs as process ``pid``."""
    return f"{RECORDER_NODE}_{pid}"


def player_command(unum: int) -> str:
    """The command topic of the left team's player ``unum``."""
    return f"/psp/left/player_{unum}/command"


def player_status(unum: int) -> str:
    """The PlanStatus topic of the left team's player ``unum``."""
    return f"/psp/left/player_{unum}/psp_status"


def player_node(unum: int) -> str:
    return f"player_{unum}"
