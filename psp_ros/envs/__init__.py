"""Learning environments over the soccer world (PettingZoo)."""

from psp_ros.envs.soccer import SoccerParallelEnv

__all__ = ["SoccerParallelEnv"]
