"""Eleven learners, no messages: identical decisions and theta from the shared state."""

from dataclasses import replace

import pytest

from psp_ros.experiments.agreement import ElevenBrains
from psp_ros.experiments.match import Match
from psp_ros.learning import load_learner_config
from psp_ros.sim.config import load_sim_config
from psp_ros.teams.planning import PSPTeam, load_planning_config

CYCLES = 2400  # 4 simulated minutes: long enough for goals, so theta moves


def _match(decide_on: str, noise: bool, seed: int = 4) -> ElevenBrains:
    cfg = load_sim_config({"observation": {"enabled": noise}})
    planning = replace(load_planning_config(), pool="plans/examples")
    # A learner that updates theta often, so agreement covers the learning as well.
    learning = {"update_every": 5, "step_size": 5.0}

    learner = load_learner_config(learning)
    team: list[ElevenBrains] = []

    def home(rng):
        team.append(ElevenBrains(cfg, rng, lambda r: PSPTeam(cfg, r, planning=planning,
                                                             learner=learner),
                                 noise_seed=seed, decide_on=decide_on))
        return team[0]

    Match(home, "opp_a", cfg, seed).run(CYCLES)
    return team[0]


@pytest.mark.slow
def test_shared_decisions_agree_at_every_cycle_with_noise_on():
    team = _match("shared", noise=True)
    assert team.agreement.rate == 1.0
    assert len(set(team.digests())) == 1
    brain = team.brains[0]
    assert brain.chooser.decisions > 5
    assert any(w != 0.0 for w in brain.chooser.theta)  # theta moved, identically everywhere


@pytest.mark.slow
def test_local_noisy_decisions_drift_apart():
    """Deciding on each player's noisy view breaks the agreement: measured, not assumed."""
    team = _match("local", noise=True)
    assert team.agreement.rate < 1.0
    assert len(set(team.digests())) > 1
