"""Copies of SoccerParallelEnv (pickle, cloudpickle, deepcopy, SuperSuit's vector envs)
draw their own episode seeds unless a seed is given."""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable

import cloudpickle
import numpy as np
import pytest

from psp_ros.envs import SoccerParallelEnv
from psp_ros.sim.config import SimConfig, load_sim_config

COPIES: dict[str, Callable[[SoccerParallelEnv], SoccerParallelEnv]] = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "cloudpickle": lambda env: cloudpickle.loads(cloudpickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}


@pytest.fixture(scope="module")
def cfg() -> SimConfig:
    return load_sim_config()


def play(env: SoccerParallelEnv, seed: int | None, steps: int = 60) -> np.ndarray:
    """The last observations of ``steps`` idle cycles from ``reset(seed=seed)``."""
    env.reset(seed=seed)
    for _ in range(steps):
        obs = env.step({a: env.idle_action() for a in env.agents})[0]
    return np.stack(list(obs.values()))


@pytest.mark.parametrize("how", sorted(COPIES))
def test_copies_differ_without_a_seed_and_agree_with_one(cfg: SimConfig, how: str) -> None:
    original = SoccerParallelEnv(config=cfg, controlled=2)
    copies = [COPIES[how](original) for _ in range(3)]
    envs = [original, *copies]
    unseeded = [play(env, None) for env in envs]
    assert len({env.episode_seed for env in envs}) == len(envs)
    for k in range(1, len(envs)):
        assert not np.array_equal(unseeded[0], unseeded[k])
    seeded = [play(env, 17) for env in envs]
    for k in range(1, len(envs)):
        np.testing.assert_array_equal(seeded[0], seeded[k])
    # and then the unseeded resets that follow a seed agree too
    follow = [(env.reset(), env.episode_seed)[1] for env in envs]
    assert len(set(follow)) == 1 and follow[0] != 17


@pytest.mark.parametrize("how", sorted(COPIES))
def test_a_copy_of_a_seeded_env_continues_its_sequence(cfg: SimConfig, how: str) -> None:
    env = SoccerParallelEnv(config=cfg, controlled=1)
    env.reset(seed=3)
    twin = COPIES[how](env)
    env.reset()
    twin.reset()
    assert env.episode_seed == twin.episode_seed


def test_supersuit_copies_play_different_matches(cfg: SimConfig) -> None:
    ss = pytest.importorskip("supersuit", reason="supersuit is not installed (pip install "
                                                 "'.[rl]')")
    n_envs, agents = 3, 2

    def vector() -> object:
        env = SoccerParallelEnv(config=cfg, controlled=agents, action_type="discrete")
        vec = ss.pettingzoo_env_to_vec_env_v1(env)
        return ss.concat_vec_envs_v1(vec, n_envs, num_cpus=0, base_class="gymnasium")

    def last_obs(vec: object, seed: int | None) -> np.ndarray:
        vec.reset(seed=seed)
        for _ in range(60):
            obs = vec.step(np.zeros(n_envs * agents, dtype=np.int64))[0]
        return obs.reshape(n_envs, agents, -1)

    unseeded = last_obs(vector(), None)
    for k in range(1, n_envs):
        assert not np.array_equal(unseeded[0], unseeded[k])
    np.testing.assert_array_equal(last_obs(vector(), 5), last_obs(vector(), 5))
