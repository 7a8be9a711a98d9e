"""examples/ppo_selfplay.py: its gradient and GAE against plain computations, and the
real entry point with a tiny budget."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ppo_selfplay.py"


@pytest.fixture(scope="module")
def ppo() -> ModuleType:
    spec = importlib.util.spec_from_file_location("ppo_selfplay", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules["ppo_selfplay"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_the_gradient_is_the_losss_by_finite_differences(ppo: ModuleType) -> None:
    rng = np.random.default_rng(0)
    m, n_obs, n_act = 40, 7, 5
    policy = ppo.LinearPolicy(n_obs, n_act, rng)
    for value in policy.params.values():
        value += 0.3 * rng.standard_normal(value.shape)
    obs = rng.standard_normal((m, n_obs))
    actions = rng.integers(n_act, size=m)
    logp_all, _ = policy.forward(obs)
    # old log-probabilities off by up to +-0.4: some ratios beyond the clip, some inside
    old_logp = logp_all[np.arange(m), actions] + rng.uniform(-0.4, 0.4, m)
    adv, ret = rng.standard_normal(m), rng.standard_normal(m)
    args = ppo.Args(ent_coef=0.05)
    _, grads = ppo.ppo_loss_and_grads(policy, obs, actions, old_logp, adv, ret, args)
    eps = 1e-6
    for name, value in policy.params.items():
        for flat in rng.choice(value.size, size=min(6, value.size), replace=False):
            k = np.unravel_index(flat, value.shape)
            saved = value[k]
            value[k] = saved + eps
            up, _ = ppo.ppo_loss_and_grads(policy, obs, actions, old_logp, adv, ret, args)
            value[k] = saved - eps
            down, _ = ppo.ppo_loss_and_grads(policy, obs, actions, old_logp, adv, ret, args)
            value[k] = saved
            assert grads[name][k] == pytest.approx((up - down) / (2 * eps), abs=1e-6), name


def test_gae_with_lambda_one_is_the_discounted_return(ppo: ModuleType) -> None:
    rng = np.random.default_rng(1)
    steps, slots, gamma = 6, 3, 0.9
    rewards, values = rng.standard_normal((steps, slots)), rng.standard_normal((steps, slots))
    dones = np.zeros((steps, slots))
    dones[3, 1] = 1.0  # slot 1 began an episode at step 3
    next_value, next_done = rng.standard_normal(slots), np.zeros(slots)
    args = ppo.Args(gamma=gamma, gae_lambda=1.0)
    adv, ret = ppo.advantages_and_returns(rewards, values, dones, next_value, next_done, args)
    for s in range(slots):
        for t in range(steps):
            total, discount, u = 0.0, 1.0, t
            while True:
                total += discount * rewards[u, s]
                if u + 1 == steps:
                    total += discount * gamma * next_value[s]
                    break
                if dones[u + 1, s]:
                    break
                discount *= gamma
                u += 1
            assert ret[t, s] == pytest.approx(total)
            assert adv[t, s] == pytest.approx(total - values[t, s])


def test_a_tiny_run_logs_episodic_returns(ppo: ModuleType,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("supersuit", reason="supersuit is not installed (pip install "
                                            "'.[rl]')")
    code = ppo.main(["--controlled", "2", "--num-envs", "2", "--max-cycles", "20",
                     "--num-steps", "20", "--total-timesteps", "80", "--update-epochs", "1"])
    assert code == 0
    out = capsys.readouterr().out.splitlines()
    returns = [line for line in out if line.startswith("global_step=")]
    assert len(returns) == 4  # 2 updates x 2 copies, each an episode of 20 cycles
    assert all("episodic_return=" in line for line in returns)
    assert out[-2].startswith("update 2/2: global_step=80")
    assert out[-1].startswith("episodes: 4, mean episodic return: ")


def test_without_supersuit_one_line(ppo: ModuleType, capsys: pytest.CaptureFixture[str],
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "supersuit", None)  # import supersuit fails
    assert ppo.main(["--total-timesteps", "10"]) == 2
    assert capsys.readouterr().err == ("examples/ppo_selfplay.py needs supersuit: "
                                       "pip install '.[rl]'\n")
