"""Team brains: the non-planning baseline and the opponents. No ROS here."""

from psp_ros.teams.base import TEAMS, Team, make_team, team_names

__all__ = ["TEAMS", "Team", "make_team", "team_names"]
