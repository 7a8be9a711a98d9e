"""Team brains: the non-planning baseline, the planning teams and the opponents. No ROS here."""

from psp_ros.teams.base import TEAMS, Team
from psp_ros.teams.factory import build_team, make_team, team_names

__all__ = ["TEAMS", "Team", "build_team", "make_team", "team_names"]
