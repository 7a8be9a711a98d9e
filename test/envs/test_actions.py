"""SoccerParallelEnv's action forms (dict, discrete, box) and its answers to bad input."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pytest
from gymnasium import spaces

from psp_ros.envs import SoccerParallelEnv
from psp_ros.envs.soccer import (
    BOX_SIZE,
    DIRECTION_LEVELS,
    HEADING,
    N_DISCRETE,
    OWN_POS,
    POWER_LEVELS,
    UniformBox,
    box_commands,
    discrete_actions,
)
from psp_ros.sim.config import SimConfig, load_sim_config
from psp_ros.sim.state import CommandKind

NONE, DASH, TURN, KICK = (int(k) for k in CommandKind)


@pytest.fixture(scope="module")
def cfg() -> SimConfig:
    return load_sim_config()


def idle_actions(env: SoccerParallelEnv, **given: Any) -> dict[str, Any]:
    return {agent: given.get(agent, env.idle_action()) for agent in env.agents}


def test_discrete_table_is_the_documented_grid(cfg: SimConfig) -> None:
    p = cfg.physics
    table = discrete_actions(p)
    assert table.shape == (N_DISCRETE, 3) == (57, 3)
    expected = {0: (NONE, 0.0, 0.0)}
    for pi, power in enumerate(POWER_LEVELS):
        for d, direction in enumerate(DIRECTION_LEVELS):
            expected[1 + 8 * pi + d] = (DASH, power * p.max_power, direction * p.max_moment)
            expected[33 + 8 * pi + d] = (KICK, power * p.max_power, direction * p.max_moment)
    for d, direction in enumerate(DIRECTION_LEVELS):
        expected[25 + d] = (TURN, 0.0, direction * p.max_moment)
    assert sorted(expected) == list(range(N_DISCRETE))
    for a, row in expected.items():
        np.testing.assert_allclose(table[a], row, err_msg=f"action {a}")
    # the documented anchors, with the default config
    np.testing.assert_allclose(table[20], (DASH, 100.0, 0.0))  # full power, straight on
    np.testing.assert_allclose(table[30], (TURN, 0.0, math.pi / 2))
    np.testing.assert_allclose(table[33], (KICK, 30.0, -3 * math.pi / 4))


def box_rule(x: np.ndarray, cfg: SimConfig) -> tuple[int, float, float]:
    """The Box rule of the env's docstring, one action at a time."""
    p = cfg.physics
    scores = list(x[:4])
    kind = scores.index(max(scores))  # the first of the highest
    power = {DASH: p.min_power + (x[4] + 1) / 2 * (p.max_power - p.min_power),
             KICK: (x[4] + 1) / 2 * p.max_power}.get(kind, 0.0)
    direction = 0.0 if kind == NONE else x[5] * p.max_moment
    return kind, power, direction


def test_box_commands_follow_the_documented_rule(cfg: SimConfig) -> None:
    rng = np.random.default_rng(0)
    box = rng.uniform(-1.5, 1.5, (500, BOX_SIZE))
    box[:50, 1] = box[:50, 2] = 2.0  # ties: the lower kind wins
    box[50:60, :4] = 0.0  # all equal: NONE
    kind, power, direction = box_commands(box, cfg.physics)
    for k, row in enumerate(box):
        np.testing.assert_allclose((kind[k], power[k], direction[k]), box_rule(row, cfg),
                                   err_msg=f"row {k}: {row}")
    assert set(kind[:50]) == {DASH} and set(kind[50:60]) == {NONE}
    kind, power, _ = box_commands(np.array([[0, 0, 0, 1, -1, 0], [0, 1, 0, 0, -1, 0]]),
                                  cfg.physics)
    assert list(kind) == [KICK, DASH] and list(power) == [0.0, -100.0]


def test_spaces_of_each_form(cfg: SimConfig) -> None:
    discrete = SoccerParallelEnv(config=cfg, action_type="discrete").action_space("left_3")
    assert isinstance(discrete, spaces.Discrete) and discrete.n == 57
    box = SoccerParallelEnv(config=cfg, action_type="box").action_space("left_3")
    assert isinstance(box, spaces.Box) and box.shape == (6,) and box.dtype == np.float32
    assert (box.low == -1).all() and (box.high == 1).all()
    assert isinstance(SoccerParallelEnv(config=cfg).action_space("left_3"), spaces.Dict)
    for form in ("dict", "discrete", "box"):
        env = SoccerParallelEnv(config=cfg, action_type=form)
        assert env.action_space("left_1").contains(env.idle_action()), form
    with pytest.raises(ValueError, match="action_type must be one of dict, discrete, box"):
        SoccerParallelEnv(config=cfg, action_type="multi")


def test_uniform_box_samples_what_gymnasium_box_samples() -> None:
    fast = UniformBox(-100.0, 100.0, (3,))
    plain = spaces.Box(-100.0, 100.0, (3,), dtype=np.float32)
    fast.seed(5)
    plain.seed(5)
    for _ in range(50):
        a, b = fast.sample(), plain.sample()
        assert a.dtype == b.dtype == np.float32
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="bounded"):
        UniformBox(-np.inf, 1.0, (2,))


TURN_LEFT = {"dict": {"kind": TURN, "power": [0.0], "direction": [math.pi / 2]},
             "discrete": 25 + 5, "box": [-1, -1, 1, -1, 0, 0.5]}
DASH_ON = {"dict": {"kind": DASH, "power": [100.0], "direction": [0.0]},
           "discrete": 1 + 8 * 2 + 3, "box": [0, 1, 0, 0, 1, 0]}


@pytest.mark.parametrize("form", ["dict", "discrete", "box"])
def test_each_form_turns_and_dashes(cfg: SimConfig, form: str) -> None:
    env = SoccerParallelEnv(config=cfg, action_type=form)
    env.reset(seed=4)
    obs = env.step(idle_actions(env, left_9=TURN_LEFT[form]))[0]
    np.testing.assert_allclose(obs["left_9"][HEADING], [0.0, 1.0], atol=1e-6)
    scale = np.array([cfg.pitch.half_length, cfg.pitch.half_width])
    start = obs["left_9"][OWN_POS] * scale
    for _ in range(10):
        obs = env.step(idle_actions(env, left_9=DASH_ON[form]))[0]
    dx, dy = obs["left_9"][OWN_POS] * scale - start
    assert dy > 6.0 and abs(dx) < 0.2 * dy


@pytest.mark.parametrize("form", ["dict", "discrete", "box"])
def test_the_same_seed_and_sampled_actions_play_the_same_episode(cfg: SimConfig,
                                                                 form: str) -> None:
    def play() -> list[np.ndarray]:
        env = SoccerParallelEnv(config=cfg, action_type=form, max_cycles=200)
        env.reset(seed=9)
        for k, agent in enumerate(env.possible_agents):
            env.action_space(agent).seed(k)
        out = []
        while env.agents:
            obs = env.step({a: env.action_space(a).sample() for a in env.agents})[0]
            out.append(np.stack(list(obs.values())))
        return out

    first, second = play(), play()
    assert len(first) == 200
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


# --- bad input -------------------------------------------------------------------------

def test_a_missing_agent_is_named(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, controlled=4)
    env.reset(seed=0)
    actions = idle_actions(env)
    del actions["left_2"], actions["left_4"]
    with pytest.raises(ValueError, match=r"^no action for left_2, left_4: every live agent"):
        env.step(actions)
    with pytest.raises(ValueError, match=r"unknown or finished agents: \['left_7'\]"):
        env.step({**idle_actions(env), "left_7": env.idle_action()})


@pytest.mark.parametrize(("form", "action", "words"), [
    ("dict", {"kind": 7, "power": [0.0], "direction": [0.0]},
     "action of left_6: kind 7 is outside Discrete(4)"),
    ("dict", {"kind": -1, "power": [0.0], "direction": [0.0]}, "action of left_6: kind -1"),
    ("dict", {"kind": 1, "power": [math.nan], "direction": [0.0]},
     "action of left_6: power nan and direction 0.0 must be finite"),
    ("dict", {"kind": 1, "power": [0.0], "direction": [math.inf]},
     "action of left_6: power 0.0 and direction inf must be finite"),
    ("dict", {"kind": 1.5, "power": [0.0], "direction": [0.0]},
     "action of left_6: expected a dict with an integer kind"),
    ("discrete", 57, "action of left_6: 57 is outside Discrete(57) (0..56)"),
    ("discrete", -1, "action of left_6: -1 is outside Discrete(57)"),
    ("discrete", 3.0, "action of left_6: expected one integer in 0..56"),
    ("discrete", np.array([1, 2]), "action of left_6: expected one integer"),
    ("box", [0, 1, 0, 0, math.nan, 0], "action of left_6: NaN or inf in"),
    ("box", [0, 1, 0, 0, 1], "action of left_6: expected 6 numbers (kind scores NONE, DASH, "
                             "TURN, KICK, power, direction), got shape (5,)"),
    ("box", "dash", "action of left_6: expected 6 numbers"),
])
def test_a_bad_action_is_an_error_naming_the_agent(cfg: SimConfig, form: str, action: Any,
                                                   words: str) -> None:
    env = SoccerParallelEnv(config=cfg, action_type=form)
    env.reset(seed=4)
    with pytest.raises(ValueError, match="^" + re.escape(words)):
        env.step(idle_actions(env, left_6=action))


def test_discrete_indices_of_numpy_types_are_taken(cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg, action_type="discrete", controlled=3)
    env.reset(seed=1)
    env.step({"left_1": np.int64(20), "left_2": np.uint64(20), "left_3": np.array(20)})
    assert env.command_stats == {"rejected": 0, "clamped": 0, "kicks_out_of_reach": 0}


def test_box_values_beyond_the_box_are_clipped_and_counted(cfg: SimConfig) -> None:
    def play(action: list[float]) -> tuple[np.ndarray, dict[str, int]]:
        env = SoccerParallelEnv(config=cfg, action_type="box")
        env.reset(seed=3)
        for _ in range(5):
            obs = env.step(idle_actions(env, left_9=action, left_10=action))[0]
        return np.stack(list(obs.values())), env.command_stats

    beyond, stats = play([0, 3, 0, 0, 4.0, -2.5])
    inside, stats_inside = play([0, 1, 0, 0, 1.0, -1.0])
    np.testing.assert_array_equal(beyond, inside)  # as if clipped into [-1, 1]
    assert stats["clamped"] == 2 * 5 and stats_inside["clamped"] == 0


def test_a_dict_power_out_of_range_is_clamped_and_counted_by_the_world(
        cfg: SimConfig) -> None:
    env = SoccerParallelEnv(config=cfg)
    env.reset(seed=4)
    env.step(idle_actions(env, left_9={"kind": DASH, "power": [300.0], "direction": [0.0]}))
    assert env.command_stats["clamped"] == 1 and env.command_stats["rejected"] == 0
