"""SoccerParallelEnv's render modes: PettingZoo's render_test, the "human" window."""

from __future__ import annotations

import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest
from pettingzoo.test import render_test
from pettingzoo.utils.conversions import parallel_to_aec

from psp_ros.envs import SoccerParallelEnv, soccer
from psp_ros.sim.config import SimConfig, load_sim_config


@pytest.fixture(scope="module")
def cfg() -> SimConfig:
    return load_sim_config()


def test_render_test_passes_without_a_display(cfg: SimConfig,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(soccer, "display_available", lambda: False)

    def env_fn(render_mode: str | None = None) -> object:
        return parallel_to_aec(SoccerParallelEnv(config=cfg, controlled=2,
                                                 render_mode=render_mode))

    with pytest.warns(UserWarning, match=r"^render_mode='human' draws nothing: no display"):
        render_test(env_fn)


def test_display_available_reads_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(soccer.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert not soccer.display_available()
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert soccer.display_available()
    monkeypatch.setattr(soccer.sys, "platform", "darwin")
    monkeypatch.delenv("WAYLAND_DISPLAY")
    assert soccer.display_available()


def test_no_gui_backend_is_one_warning(cfg: SimConfig, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(soccer, "display_available", lambda: True)
    monkeypatch.setattr(soccer, "gui_backend", lambda: None)
    env = SoccerParallelEnv(config=cfg, controlled=1, render_mode="human")
    with pytest.warns(UserWarning, match="no GUI backend of matplotlib loads") as record:
        env.reset(seed=0)
        env.step({"left_1": env.idle_action()})
        assert env.render() is None
    assert len(record) == 1


def test_human_mode_draws_every_cycle_in_a_window(cfg: SimConfig,
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    # A display and a backend that loads: Agg stands in for the GUI one.
    monkeypatch.setattr(soccer, "display_available", lambda: True)
    monkeypatch.setattr(soccer, "gui_backend", lambda: "agg")
    human = SoccerParallelEnv(config=cfg, controlled=1, render_mode="human")
    frames = SoccerParallelEnv(config=cfg, controlled=1, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*non-interactive.*")
        human.reset(seed=2)
        frames.reset(seed=2)
        window = human._window
        first = frames.render()
        np.testing.assert_array_equal(window.frame, first)
        for _ in range(3):
            human.step({"left_1": human.idle_action()})
            frames.step({"left_1": frames.idle_action()})
        assert human.render() is None
    np.testing.assert_array_equal(window.frame, frames.render())
    assert not np.array_equal(window.frame, first)  # the clock in the title moved on
    number = window._fig.number
    assert plt.fignum_exists(number)
    human.close()
    assert not plt.fignum_exists(number)
