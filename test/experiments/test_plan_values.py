"""Counterfactual plan values: the forcing chooser, the branching, the analysis maths."""

import copy
import json
import math

import numpy as np
import pytest

from psp_ros.cli.main import main
from psp_ros.config import config_dir
from psp_ros.experiments import plan_values as pv
from psp_ros.sim.config import load_sim_config
from psp_ros.teams.planning import RandomChooser

POOL = config_dir() / "plans" / "pool30"


def test_forcing_chooser_draws_its_own_choice_first_and_logs_sizes():
    plain, forcing = RandomChooser(7), pv.ForcingChooser(RandomChooser(7))
    feats = np.zeros((4, 3))
    forcing.force = 3
    assert forcing.decide(feats) == 3
    plain.decide(feats)
    # After a forced choice the stream is where the plain chooser's is.
    assert [forcing.decide(feats) for _ in range(5)] == [plain.decide(feats) for _ in range(5)]
    assert forcing.log == [4] * 6 and forcing.force is None
    forcing.force = 4
    with pytest.raises(RuntimeError, match="forced choice 4 of 4"):
        forcing.decide(feats)


def test_boltzmann_matches_hand_values():
    p = pv.boltzmann(np.array([[1.0, 0, 0], [0, 0, 0]]), np.array([math.log(3.0), 0, 0]))
    assert p == pytest.approx([0.75, 0.25])


def _sample(feats, goals, names):
    return pv.DecisionSample(1, 0, tuple(names), np.array(feats, float), np.array(goals, float))


def test_summarise_by_hand():
    # Decision 1: plan a (to the left) scores, b not; decision 2: d (no feature) scores,
    # c (to the right) not. So theta should like "left" and dislike "right".
    s1 = _sample([[1, 0, 0], [0, 0, 0]], [1, 0], "ab")
    s2 = _sample([[0, 1, 0], [0, 0, 0]], [0, 1], "cd")
    out = pv.summarise([s1, s2], grid_values=(-16.0, 0.0, 16.0))
    assert out["uniform"]["mean"] == pytest.approx(0.5)
    assert {k: v["mean"] for k, v in out["plans"].items()} == \
        pytest.approx({"a": 0.5, "b": -0.5, "c": -0.5, "d": 0.5})
    assert out["best_theta"][:2] == [16.0, -16.0]
    sig = 1.0 / (1.0 + math.exp(-16.0))
    assert out["best_theta_gain_in_sample"]["mean"] == pytest.approx(sig - 0.5)
    # Held out: theta picked on s1 alone is the first grid point with w1 = 16, i.e.
    # (16, -16, -16), which on s2 plays d almost surely (+0.5); theta picked on s2 is
    # (-16, -16, -16), which on s1 plays b almost surely (-0.5): no gain on average.
    assert out["held_out_gain"]["mean"] == pytest.approx(0.0, abs=1e-6)
    assert out["held_out_gain"]["relative"] == pytest.approx(0.0, abs=1e-6)
    assert out["decisions"] == 2 and out["mean_active"] == 2.0
    # By plan: on s1 alone a is best, but s2 has neither a nor b (all count 0), so its
    # first plan, c, is chosen: -0.5. On s2 alone d is best; on s1 neither is active,
    # first plan a: +0.5. Mean 0.
    assert out["plan_preference_held_out_gain"]["mean"] == pytest.approx(0.0)
    s3 = _sample([[0, 0, 0], [0, 0, 0]], [1, 0], "ab")
    s4 = _sample([[0, 0, 0], [0, 0, 0]], [0, 1], "ba")
    # The same plan a scores in both: a preference learned on either half picks a on
    # the other (+0.5 each), while no theta can (equal features: uniform, 0).
    both = pv.summarise([s3, s4], grid_values=(-16.0, 0.0, 16.0))
    assert both["plan_preference_held_out_gain"]["mean"] == pytest.approx(0.5)
    assert both["plan_preference_held_out_gain"]["relative"] == pytest.approx(1.0)
    assert both["held_out_gain"]["mean"] == pytest.approx(0.0)
    with pytest.raises(ValueError, match="at least 2"):
        pv.summarise([s1])


def test_forcing_the_choice_the_chooser_makes_changes_nothing():
    """Common random numbers: a copy forced to the plan the chooser would have picked
    plays exactly the match; a copy forced to another plan starts that plan."""
    cfg = load_sim_config()
    (cycle,) = pv.choice_cycles("opp_b", POOL, cfg, 3, 1)
    m = pv._match("opp_b", POOL, cfg, 3)
    while m.state.cycle < cycle:
        m.step()
    active = m.home.executor.active(m.state)
    assert len(active) > 1
    m.step()
    picked = [i for i, _ in active].index(m.home.run.index)
    other = (picked + 1) % len(active)
    m0 = pv._match("opp_b", POOL, cfg, 3)
    while m0.state.cycle < cycle:
        m0.step()
    same, diff = copy.deepcopy(m0), copy.deepcopy(m0)
    same.home.chooser.force, diff.home.chooser.force = picked, other
    same.step()
    diff.step()
    assert diff.home.run.index == active[other][0]
    for _ in range(150):
        m.step()
        same.step()
    assert np.array_equal(same.state.pos, m.state.pos)
    assert np.array_equal(same.state.ball_pos, m.state.ball_pos)


def test_branch_values_is_deterministic_and_well_formed():
    cfg = load_sim_config()
    cycles = pv.choice_cycles("opp_a", POOL, cfg, 5, 2)
    assert len(cycles) == 2 and cycles[0] < cycles[1]
    a = pv.branch_values("opp_a", POOL, cfg, 5, cycles, 40)
    b = pv.branch_values("opp_a", POOL, cfg, 5, cycles, 40)
    for x, y in zip(a, b, strict=True):
        assert x.plans == y.plans and len(x.plans) > 1
        assert x.features.shape == (len(x.plans), 3)
        assert np.array_equal(x.goals, y.goals) and np.array_equal(x.features, y.features)
        assert (x.goals >= 0).all()


def test_cli_writes_samples_summary_and_plot(tmp_path, capsys):
    out = tmp_path / "pv"
    assert main(["plan-values", "--opponent", "opp_a", "--pool", str(POOL), "--decisions",
                 "3", "--seeds", "4", "--horizon", "2", "--warmup", "0", "--jobs", "1",
                 "--quiet", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["decisions"] == 3 and summary["opponent"] == "opp_a"
    rows = (out / "samples.csv").read_text().splitlines()
    assert rows[0].startswith("seed,decision,cycle,plan,f_left") and len(rows) > 3
    assert (out / "advantages.png").stat().st_size > 1000
    assert "held out" in capsys.readouterr().out


@pytest.mark.parametrize(("args", "needle"), [
    (["--opponent", "opp_c"], "unknown team 'opp_c'"),
    (["--pool", "no/such/pool"], "no plan pool 'no/such/pool'"),
])
def test_cli_bad_input_is_one_clear_line(tmp_path, capsys, args, needle):
    assert main(["plan-values", *args, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_report_shows_plan_values_beside_the_experiments(tmp_path):
    from psp_ros.cli.plan_values import write
    from psp_ros.experiments.report import write_report

    samples = [_sample([[1, 0, 0], [0, 0, 0]], [1, 0], "ab"),
               _sample([[0, 1, 0], [0, 0, 0]], [0, 1], "cd")]
    summary = pv.summarise(samples)
    summary.update(opponent="opp_b", pool="pool45", seeds=[21, 22], decisions_per_seed=1,
                   horizon_s=20.0, warmup_s=60.0)
    write(tmp_path / "plan_values_opp_b", samples, summary)
    page = write_report(tmp_path).read_text()
    assert "## What the plan choice is worth" in page
    assert "| opp_b | pool45 | 2 | 20 s | 0.500 ± " in page
    assert "--opponent opp_b --pool plans/pool45 --seeds 21 22 --decisions 1 --horizon 20`" \
        in page
    assert "](plan_values_opp_b/advantages.png)" in page


@pytest.mark.parametrize(("args", "needle"), [
    (["--decisions", "1", "--seeds", "21"],
     "--decisions 1 with 1 seed gives 1 decision, and the held-out gains need at least 2 "
     "(chosen on one half, scored on the other): use --decisions 2 or more, or more --seeds"),
])
def test_too_few_decisions_are_refused_before_anything_runs(tmp_path, capsys, args, needle):
    assert main(["plan-values", *args, "--out", str(tmp_path / "x")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and f"psp-ros plan-values: error: {needle}" in err
    assert "Traceback" not in err and not (tmp_path / "x").exists()


def test_no_plan_with_enough_samples_says_how_to_get_them():
    s1 = _sample([[1, 0, 0], [0, 0, 0]], [1, 0], "ab")
    s2 = _sample([[0, 1, 0], [0, 0, 0]], [0, 1], "ac")
    text = pv.format_summary(pv.summarise([s1, s2]), 200)
    heading = "  plan advantage over the plans active with it (most and least):"
    assert text.splitlines()[-2] == heading
    assert text.splitlines()[-1] == (
        f"    none listed: no plan was active at {pv.MIN_PLAN_SAMPLES} or more decisions "
        "(the most: 2 of 2); run more --decisions or --seeds to list them")
    many = pv.format_summary(pv.summarise([s1, s2] * pv.MIN_PLAN_SAMPLES), 200)
    assert "none listed" not in many and "    a " in many
