"""Plan-selection learning of PSP: Boltzmann policy over active plans + GPOMDP (eq. (5)).

Plain Python and numpy, no ROS: each agent owns a :class:`PSPLearner`; agents agree
without messages because every input (seed, features, rewards) is shared.
"""

from psp_ros.learning.agent import LearnerState, PSPLearner, decision_uniform
from psp_ros.learning.checkpoint import (
    Checkpoint,
    PoolIdentity,
    check_checkpoint,
    load_checkpoint,
    save_checkpoint,
)
from psp_ros.learning.config import LearnerConfig, load_learner_config
from psp_ros.learning.gpomdp import GPOMDP, EstimatorState
from psp_ros.learning.policy import BoltzmannPolicy

__all__ = [
    "GPOMDP",
    "BoltzmannPolicy",
    "Checkpoint",
    "EstimatorState",
    "LearnerConfig",
    "LearnerState",
    "PSPLearner",
    "PoolIdentity",
    "check_checkpoint",
    "decision_uniform",
    "load_checkpoint",
    "load_learner_config",
    "save_checkpoint",
]
