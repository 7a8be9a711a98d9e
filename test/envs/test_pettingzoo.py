"""SoccerParallelEnv: PettingZoo API conformance, seeding, bounds and command effects."""

from __future__ import annotations

import math
import re
import warnings
from typing import Any

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, seed_test
from pettingzoo.utils.conversions import parallel_to_aec

from psp_ros.envs import SoccerParallelEnv
from psp_ros.envs.soccer import HEADING, OBS_SIZE, OWN_POS, PLAY_MODE, TEAMMATES
from psp_ros.experiments.match import Match
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.referee import derive_streams
from psp_ros.sim.state import N_PER_TEAM, CommandKind, Commands, PlayMode, WorldState
from psp_ros.teams import Team, make_team


@pytest.fixture(scope="module")
def cfg() -> SimConfig:
    return load_sim_config()


def seeded_spaces(env: SoccerParallelEnv, seed: int) -> None:
    """Seed every agent's action space (agent k with seed + k)."""
    for k, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(seed + k)


def random_actions(env: SoccerParallelEnv) -> dict[str, Any]:
    return {agent: env.action_space(agent).sample() for agent in env.agents}


def idle_actions(env: SoccerParallelEnv, **given: Any) -> dict[str, Any]:
    """Every live agent's idle action, but the ``given`` ones."""
    return {agent: given.get(agent, env.idle_action()) for agent in env.agents}


def rollout(env: SoccerParallelEnv, seed: int, steps: int) -> tuple[list, list]:
    """Observations (stacked per step) and rewards of ``steps`` random-action cycles."""
    obs, _ = env.reset(seed=seed)
    seeded_spaces(env, 1000)
    observations, rewards = [np.stack(list(obs.values()))], []
    for _ in range(steps):
        obs, rew, _, _, _ = env.step(random_actions(env))
        observations.append(np.stack(list(obs.values())))
        rewards.append(list(rew.values()))
    return observations, rewards


def world_pos(obs: np.ndarray, cfg: SimConfig) -> np.ndarray:
    return obs[OWN_POS] * np.array([cfg.pitch.half_length, cfg.pitch.half_width])


@pytest.mark.parametrize("form", ["dict", "discrete", "box"])
def test_parallel_api(cfg: SimConfig, form: str) -> None:
    env = SoccerParallelEnv(config=cfg, action_type=form)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the API test reports problems as warnings
        parallel_api_test(env, num_cycles=200)


@pytest.mark.parametrize("form", ["discrete", "box"])
def test_aec_api_and_seed_test_of_the_flat_forms(cfg: SimConfig, form: str) -> None:
    def env_fn() -> object:
        return parallel_to_aec(SoccerParallelEnv(config=cfg, controlled=3, max_cycles=100,
                                                 action_type=form))

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        api_test(env_fn(), num_cycles=50)
    seed_test(env_fn, num_cycles=50)


def test_spaces_and_metadata(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg)
    assert env.possible_agents == [f"left_{u}" for u in range(1, 12)]
    assert env.metadata["name"] == "psp_soccer_v0"
    box = env.observation_space("left_1")
    assert box.shape == (OBS_SIZE,) and box.dtype == np.float32
    assert env.action_space("left_1") is not env.action_space("left_2")
    assert env.action_space("left_1")["kind"].n == len(CommandKind)


def test_same_seed_same_episode_other_seed_differs(cfg: SimConfig) -> None:
    obs_a, rew_a = rollout(SoccerParallelEnv(config=cfg), seed=7, steps=300)
    obs_b, rew_b = rollout(SoccerParallelEnv(config=cfg), seed=7, steps=300)
    for a, b in zip(obs_a, obs_b, strict=True):
        np.testing.assert_array_equal(a, b)
    assert rew_a == rew_b
    obs_c, _ = rollout(SoccerParallelEnv(config=cfg), seed=8, steps=300)
    assert not np.array_equal(obs_a[-1], obs_c[-1])


def test_unseeded_reset_follows_last_seed(cfg: SimConfig) -> None:
    def next_seeds(env: SoccerParallelEnv) -> list[int | None]:
        seeds = []
        for _ in range(2):
            env.reset()
            seeds.append(env.episode_seed)
        return seeds

    env = SoccerParallelEnv(config=cfg)
    env.reset(seed=3)
    first = next_seeds(env)
    env.reset(seed=3)
    assert next_seeds(env) == first and len({3, *first}) == 3
    assert next_seeds(SoccerParallelEnv(config=cfg)) != next_seeds(SoccerParallelEnv(config=cfg))


class _GoalieIdle(Team):
    """The non-planning brain, except that player 1 does nothing (as an idle agent)."""

    def __init__(self, inner: Team) -> None:
        super().__init__(inner.cfg, inner.rng)
        self.inner = inner

    def act(self, obs: WorldState) -> Commands:
        cmd = self.inner.act(obs)
        cmd.set(0, CommandKind.NONE)
        return cmd


def test_episode_is_the_match_of_the_same_seed(cfg: SimConfig) -> None:
    seed = 11
    _, left_rng, _ = derive_streams(seed, 3)
    match = Match(_GoalieIdle(make_team("non-planning", cfg, left_rng)), "opp_a", cfg, seed)
    env = SoccerParallelEnv(config=cfg, controlled=1)
    env.reset(seed=seed)
    scale = np.array([cfg.pitch.half_length, cfg.pitch.half_width])
    for _ in range(200):
        obs = env.step({"left_1": {"kind": 0, "power": [0.0], "direction": [0.0]}})[0]
        state = match.step()
    expected = np.clip(state.pos / scale, -1.2, 1.2).astype(np.float32)
    np.testing.assert_allclose(obs["left_1"][OWN_POS], expected[0], atol=1e-6)
    np.testing.assert_allclose(obs["left_1"][TEAMMATES].reshape(-1, 2), expected[1:N_PER_TEAM],
                               atol=1e-6)


def test_observations_stay_in_bounds(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, max_cycles=500)
    observations, _ = rollout(env, seed=5, steps=500)
    box = env.observation_space("left_1")
    for step in observations:
        assert all(box.contains(row) for row in step)
    assert not env.agents  # truncated after max_cycles


def test_partial_control_uses_the_brain(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, controlled=3)
    obs, infos = env.reset(seed=2)
    assert env.agents == ["left_1", "left_2", "left_3"] and set(obs) == set(infos)
    start = obs["left_1"][TEAMMATES].reshape(-1, 2)[2:]  # uniform numbers 4..11
    seeded_spaces(env, 0)
    for _ in range(50):
        obs, rew, term, trunc, infos = env.step(random_actions(env))
    assert set(obs) == set(rew) == set(term) == set(trunc) == set(env.agents)
    moved = np.hypot(*(obs["left_1"][TEAMMATES].reshape(-1, 2)[2:] - start).T)
    assert (moved > 0.01).any()  # the brain moves the players nobody controls


def test_dash_moves_along_heading(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg)
    obs, _ = env.reset(seed=4)
    agent = "left_9"
    turn = {"kind": int(CommandKind.TURN), "power": [0.0], "direction": [math.pi / 2]}
    obs = env.step(idle_actions(env, **{agent: turn}))[0]  # at rest: the full moment
    np.testing.assert_allclose(obs[agent][HEADING], [0.0, 1.0], atol=1e-6)
    start = world_pos(obs[agent], cfg)
    dash = {"kind": int(CommandKind.DASH), "power": [100.0], "direction": [0.0]}
    for _ in range(10):
        obs = env.step(idle_actions(env, **{agent: dash}))[0]
    dx, dy = world_pos(obs[agent], cfg) - start
    assert dy > 6.0 and abs(dx) < 0.2 * dy


def test_truncation_ends_the_episode(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, max_cycles=5, controlled=2)
    env.reset(seed=1)
    for cycle in range(1, 6):
        obs, rew, term, trunc, infos = env.step(idle_actions(env))
        assert infos["left_1"]["cycle"] == cycle and rew == {"left_1": 0.0, "left_2": 0.0}
        assert not any(term.values()) and all(trunc.values()) == (cycle == 5)
    assert env.agents == []
    play_on = np.eye(len(PlayMode))[PlayMode.PLAY_ON]  # the brain has kicked off
    np.testing.assert_array_equal(obs["left_2"][PLAY_MODE], play_on)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(idle_actions(env))


def test_render_rgb_array(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, render_mode="rgb_array", controlled=1)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert SoccerParallelEnv(config=cfg).render() is None


def test_bad_arguments_are_rejected(cfg: SimConfig) -> None:
    with pytest.raises(ValueError, match="opp_a"):
        SoccerParallelEnv(opponent="opp_z", config=cfg)
    with pytest.raises(ValueError, match="controlled"):
        SoccerParallelEnv(config=cfg, controlled=12)
    env = SoccerParallelEnv(config=cfg, controlled=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="left_5"):
        env.step({"left_5": {"kind": 0, "power": [0.0], "direction": [0.0]}})


@pytest.mark.parametrize(("action", "words"), [
    ({"kind": 1, "direction": [0.0]}, "action of left_9: no 'power' (an action is a dict"),
    ({"kind": "dash", "power": [1.0], "direction": [0.0]}, "action of left_9: expected a "
                                                           "dict with an integer kind"),
    ({"kind": 1, "power": [1.0, 2.0], "direction": [0.0]}, "action of left_9: expected"),
    ([1, 2, 3], "action of left_9: expected a dict"),
])
def test_a_malformed_action_is_a_clear_error(cfg: SimConfig, action: Any, words: str) -> None:
    env = SoccerParallelEnv(config=cfg)
    env.reset(seed=4)
    with pytest.raises(ValueError, match="^" + re.escape(words)):
        env.step(idle_actions(env, left_9=action))
