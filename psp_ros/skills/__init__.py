"""Individual skills: intercept, dribble, pass, shoot, positioning, marking, goalkeeping.

Skills read a team's own-frame view of the world (``TeamView``) and write commands
for some of its 11 players into a ``Commands`` object. They are vectorised over
players where a whole team uses the same skill (positioning, marking), so a cycle
of a full team costs tens of microseconds. No ROS here.
"""

from psp_ros.skills.core import (
    TeamView,
    dribble,
    go_to,
    goalkeeper,
    intercept,
    kick_to,
    mark_point,
    pass_to,
    shoot,
    shot_target,
)
from psp_ros.skills.orders import Orders

__all__ = [
    "Orders",
    "TeamView",
    "dribble",
    "go_to",
    "goalkeeper",
    "intercept",
    "kick_to",
    "mark_point",
    "pass_to",
    "shoot",
    "shot_target",
]
