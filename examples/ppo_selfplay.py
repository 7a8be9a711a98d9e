"""PPO on the soccer env with CleanRL's PettingZoo recipe and a NumPy policy.

The recipe of CleanRL's multi-agent PPO: the Parallel env becomes a vector env with one
slot per agent (``supersuit.pettingzoo_env_to_vec_env_v1``), copies of it are
concatenated (``concat_vec_envs_v1(..., base_class="gymnasium")``), and one policy acts
for every slot: the agents share its parameters and learn from each other's play (the
opponent is a fixed brain, ``--opponent``). The policy is a linear softmax over the 57
discrete actions with a linear value head, trained with the clipped PPO objective, GAE
and Adam, all in NumPy, so it runs wherever the env does. Each finished episode logs its
return (the team's goals with the default reward).

    pip install '.[rl]'   # supersuit
    python examples/ppo_selfplay.py --total-timesteps 20000

This is a smoke-sized example of the plumbing, not a tuned learner: a few thousand
steps show that it runs and logs, not that it scores.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from dataclasses import dataclass

import numpy as np
from gymnasium.vector import VectorEnv

from psp_ros.envs import SoccerParallelEnv


@dataclass
class Args:
    """Hyperparameters (each is also a command-line option, ``--total-timesteps``...)."""

    seed: int = 1
    """seed of the env copies (copy i: seed + i), the action draws and the weights"""
    opponent: str = "opp_a"
    """the right team's brain"""
    controlled: int = 11
    """agents per env copy (left_1 .. left_N); the other left players are the brain's"""
    max_cycles: int = 300
    """cycles per episode (30 simulated seconds)"""
    num_envs: int = 2
    """env copies in the vector env; it has num_envs * controlled slots"""
    num_steps: int = 128
    """vector steps per rollout"""
    total_timesteps: int = 5000
    """env cycles to play, summed over the copies"""
    learning_rate: float = 2.5e-3
    """Adam's step size"""
    gamma: float = 0.99
    """discount"""
    gae_lambda: float = 0.95
    """lambda of generalised advantage estimation"""
    update_epochs: int = 4
    """passes over each rollout"""
    num_minibatches: int = 4
    """minibatches per pass"""
    clip_coef: float = 0.2
    """PPO's ratio clip"""
    ent_coef: float = 0.01
    """weight of the entropy bonus"""
    vf_coef: float = 0.5
    """weight of the value loss"""
    max_grad_norm: float = 0.5
    """global gradient norm clip"""


def parse_args(argv: list[str] | None = None) -> Args:
    """``Args`` from the command line, one ``--option`` per field."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Args):
        parser.add_argument("--" + f.name.replace("_", "-"), type=type(f.default),
                            default=f.default)
    args = Args(**vars(parser.parse_args(argv)))
    assert args.num_steps * args.num_envs * args.controlled >= args.num_minibatches, \
        "a rollout must have at least one sample per minibatch"
    return args


class LinearPolicy:
    """logits = obs W + b over the actions, value = obs v + c."""

    def __init__(self, n_obs: int, n_actions: int, rng: np.random.Generator) -> None:
        self.params = {"W": 0.01 * rng.standard_normal((n_obs, n_actions)),
                       "b": np.zeros(n_actions), "v": np.zeros(n_obs), "c": np.zeros(1)}

    def forward(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Log-probabilities (n, actions) and values (n,) of a batch of observations."""
        p = self.params
        logits = obs @ p["W"] + p["b"]
        logits -= logits.max(axis=1, keepdims=True)
        logp = logits - np.log(np.exp(logits).sum(axis=1, keepdims=True))
        return logp, obs @ p["v"] + p["c"][0]


def ppo_loss_and_grads(policy: LinearPolicy, obs: np.ndarray, actions: np.ndarray,
                       old_logp: np.ndarray, advantages: np.ndarray, returns: np.ndarray,
                       args: Args) -> tuple[float, dict[str, np.ndarray]]:
    """CleanRL's PPO loss on one minibatch (advantages as given) and its gradient."""
    m = len(obs)
    logp_all, value = policy.forward(obs)
    prob = np.exp(logp_all)
    logp = logp_all[np.arange(m), actions]
    ratio = np.exp(logp - old_logp)
    clipped = np.clip(ratio, 1 - args.clip_coef, 1 + args.clip_coef)
    surrogate = np.minimum(ratio * advantages, clipped * advantages)
    entropy = -(prob * logp_all).sum(axis=1)
    loss = (-surrogate.mean() + args.vf_coef * 0.5 * ((value - returns) ** 2).mean()
            - args.ent_coef * entropy.mean())
    # d loss / d logits: the surrogate's through log p(action) where the ratio term is
    # the smaller, the entropy's through d H / d z_j = -p_j (log p_j + H)
    active = ratio * advantages <= clipped * advantages
    d_logp = -(active * ratio * advantages) / m
    onehot = np.zeros_like(prob)
    onehot[np.arange(m), actions] = 1.0
    d_logits = d_logp[:, None] * (onehot - prob)
    d_logits += args.ent_coef * prob * (logp_all + entropy[:, None]) / m
    d_value = args.vf_coef * (value - returns) / m
    grads = {"W": obs.T @ d_logits, "b": d_logits.sum(axis=0), "v": obs.T @ d_value,
             "c": np.array([d_value.sum()])}
    return float(loss), grads


class Adam:
    """Adam with a global gradient-norm clip, over a dict of arrays."""

    def __init__(self, params: dict[str, np.ndarray], lr: float, max_norm: float) -> None:
        self.params, self.lr, self.max_norm, self.t = params, lr, max_norm, 0
        self.m = {k: np.zeros_like(v) for k, v in params.items()}
        self.v = {k: np.zeros_like(v) for k, v in params.items()}

    def step(self, grads: dict[str, np.ndarray]) -> None:
        norm = np.sqrt(sum(float((g ** 2).sum()) for g in grads.values()))
        scale = min(1.0, self.max_norm / (norm + 1e-8))
        self.t += 1
        for k, g in grads.items():
            g = g * scale
            self.m[k] = 0.9 * self.m[k] + 0.1 * g
            self.v[k] = 0.999 * self.v[k] + 0.001 * g * g
            m_hat = self.m[k] / (1 - 0.9 ** self.t)
            v_hat = self.v[k] / (1 - 0.999 ** self.t)
            self.params[k] -= self.lr * m_hat / (np.sqrt(v_hat) + 1e-8)


def advantages_and_returns(rewards: np.ndarray, values: np.ndarray, dones: np.ndarray,
                           next_value: np.ndarray, next_done: np.ndarray,
                           args: Args) -> tuple[np.ndarray, np.ndarray]:
    """GAE over a (steps, slots) rollout; ``dones[t]``: slot t's observation began an
    episode (CleanRL's convention); an episode's end is not bootstrapped."""
    adv = np.zeros_like(rewards)
    last = np.zeros(rewards.shape[1])
    for t in reversed(range(len(rewards))):
        if t == len(rewards) - 1:
            not_done, after = 1.0 - next_done, next_value
        else:
            not_done, after = 1.0 - dones[t + 1], values[t + 1]
        delta = rewards[t] + args.gamma * after * not_done - values[t]
        last = delta + args.gamma * args.gae_lambda * not_done * last
        adv[t] = last
    return adv, adv + values


def make_envs(args: Args) -> VectorEnv:
    """CleanRL's recipe: one vector slot per agent, ``num_envs`` copies side by side."""
    import supersuit as ss

    env = SoccerParallelEnv(opponent=args.opponent, max_cycles=args.max_cycles,
                            controlled=args.controlled, action_type="discrete")
    envs = ss.pettingzoo_env_to_vec_env_v1(env)
    envs = ss.concat_vec_envs_v1(envs, args.num_envs, num_cpus=0, base_class="gymnasium")
    envs.single_observation_space = envs.observation_space
    envs.single_action_space = envs.action_space
    return envs


def train(args: Args) -> list[float]:
    """Run PPO; print one line per update and per finished episode; return the returns."""
    rng = np.random.default_rng(args.seed)
    envs = make_envs(args)
    n_obs = envs.single_observation_space.shape[0]
    n_actions = envs.single_action_space.n
    slots = envs.num_envs  # copies x agents
    policy = LinearPolicy(n_obs, n_actions, rng)
    optimiser = Adam(policy.params, args.learning_rate, args.max_grad_norm)
    batch = args.num_steps * slots
    minibatch = batch // args.num_minibatches
    updates = max(1, args.total_timesteps // (args.num_steps * args.num_envs))

    obs_buf = np.zeros((args.num_steps, slots, n_obs))
    act_buf = np.zeros((args.num_steps, slots), dtype=np.int64)
    logp_buf, rew_buf, done_buf, val_buf = (np.zeros((args.num_steps, slots))
                                            for _ in range(4))
    next_obs, _ = envs.reset(seed=args.seed)
    next_done = np.zeros(slots)
    running = np.zeros(slots)
    returns_seen: list[float] = []
    cycles, start = 0, time.perf_counter()
    for update in range(1, updates + 1):
        for t in range(args.num_steps):
            obs_buf[t], done_buf[t] = next_obs, next_done
            logp_all, value = policy.forward(next_obs)
            # one categorical draw per slot (inverse CDF)
            cdf = np.exp(logp_all).cumsum(axis=1)
            u = rng.random(slots)[:, None] * cdf[:, -1:]
            action = np.minimum((cdf < u).sum(axis=1), n_actions - 1)
            act_buf[t], val_buf[t] = action, value
            logp_buf[t] = logp_all[np.arange(slots), action]
            next_obs, reward, term, trunc, _ = envs.step(action)
            rew_buf[t] = reward
            next_done = np.logical_or(term, trunc).astype(float)
            cycles += args.num_envs
            running += reward
            for copy in range(args.num_envs):
                first = copy * args.controlled  # every agent of a copy ends together
                if next_done[first]:
                    # the reward is global: each agent's return is the team's
                    returns_seen.append(float(running[first]))
                    print(f"global_step={cycles}, episodic_return={running[first]:.1f}",
                          flush=True)
                    running[first:first + args.controlled] = 0.0
        _, next_value = policy.forward(next_obs)
        adv, ret = advantages_and_returns(rew_buf, val_buf, done_buf, next_value,
                                          next_done, args)
        b_obs, b_act = obs_buf.reshape(batch, n_obs), act_buf.reshape(batch)
        b_logp, b_adv, b_ret = logp_buf.reshape(batch), adv.reshape(batch), ret.reshape(batch)
        for _ in range(args.update_epochs):
            order = rng.permutation(batch)
            for k in range(0, batch - minibatch + 1, minibatch):
                idx = order[k:k + minibatch]
                a = b_adv[idx]
                a = (a - a.mean()) / (a.std() + 1e-8)
                loss, grads = ppo_loss_and_grads(policy, b_obs[idx], b_act[idx],
                                                 b_logp[idx], a, b_ret[idx], args)
                optimiser.step(grads)
        rate = cycles / (time.perf_counter() - start)
        print(f"update {update}/{updates}: global_step={cycles}, loss={loss:.4f}, "
              f"{rate:,.0f} cycles/s", flush=True)
    envs.close()
    return returns_seen


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        import supersuit  # noqa: F401
    except ImportError:
        print("examples/ppo_selfplay.py needs supersuit: pip install '.[rl]'",
              file=sys.stderr)
        return 2
    returns = train(args)
    mean = f"{np.mean(returns):.2f}" if returns else "none finished"
    print(f"episodes: {len(returns)}, mean episodic return: {mean}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
