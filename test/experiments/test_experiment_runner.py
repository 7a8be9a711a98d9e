"""Experiment specs, runs, resumption, statistics, outputs and the CLI (tiny budgets)."""

import csv
import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest

from psp_ros.cli.main import main
from psp_ros.config import ConfigError, config_dir
from psp_ros.experiments.metrics import WindowedRate, rates_from_goals
from psp_ros.experiments.runner import fingerprints, run_experiment, run_one
from psp_ros.experiments.spec import ExperimentSpec, Method, load_spec
from psp_ros.experiments.stats import mean_ci, write_outputs

SPECS = ("fig4", "fig5", "fig6", "fig7")


def _tiny(name: str, **kw) -> ExperimentSpec:
    # 3 windows of 1 simulated minute, one seed.
    return load_spec(name).scaled(hours=0.05, seeds=1, window_minutes=1.0)


@pytest.mark.parametrize("name", SPECS)
def test_every_paper_spec_loads(name):
    spec = load_spec(name)
    assert spec.hours == 20 and spec.window_minutes == 15 and len(spec.seeds) >= 5
    assert all(m.name in spec.paper for m in spec.methods)


def test_spec_errors_are_clear(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("title: t\nopponent: opp_a\nmethods:\n  - {name: x, team: psp}\n")
    with pytest.raises(ConfigError, match="psp needs a pool"):
        load_spec(bad)
    with pytest.raises(ConfigError, match="known specs: fig4, fig5, fig5_seeds6_10, fig6, fig7"):
        load_spec("fig9")


def test_mean_ci_against_hand_computation():
    mean, half = mean_ci(np.array([1.0, 2.0, 3.0]))
    # sd = 1, t(0.975, 2) = 4.303: half-width 4.303 / sqrt(3) = 2.4843
    assert mean == pytest.approx(2.0) and half == pytest.approx(4.303 / math.sqrt(3))
    assert mean_ci(np.array([5.0]))[1] == 0.0


@pytest.mark.parametrize(("name", "team", "window_minutes", "checkpointed"), [
    ("fig5", "psp", 1.0, 1200),  # killed at the end: the last checkpoint is window 2's
    # Killed at cycle 3000, after window 1 (1800): a pickled match restored at 1800
    # (pymunk drops its contact impulses) scores differently from the run itself.
    ("fig4", "non-planning", 3.0, 1800),
])
def test_a_killed_run_resumes_bit_for_bit(tmp_path, name, team, window_minutes,
                                          checkpointed):
    spec = load_spec(name).scaled(hours=window_minutes * 3 / 60, seeds=1,
                                  window_minutes=window_minutes)
    method = next(m for m in spec.methods if m.team == team)
    whole = run_one(spec, method, 1, tmp_path / "a" / spec.name)

    class Killed(Exception):
        pass

    seen = [0]

    def kill_after_first_window(key, n):
        seen[0] += n
        if seen[0] >= spec.window_cycles:
            raise Killed

    out = tmp_path / "b" / spec.name
    with pytest.raises(Killed):
        run_one(spec, method, 1, out, progress=kill_after_first_window)
    ckpt = out / "checkpoints" / f"{method.name}_seed1.json"
    assert json.loads(ckpt.read_text())["done"] == checkpointed
    resumed = run_one(spec, method, 1, out)
    assert resumed.rates == whole.rates and resumed.score == whole.score
    assert resumed.theta == whole.theta and resumed.decisions == whole.decisions
    assert not ckpt.exists()


def _checkpoint(spec: ExperimentSpec, out, content: dict | str = ""):
    """Write the checkpoint of ``spec``'s first method, seed 1, into ``out``: its own
    fingerprint at the first window and a digest no replay gives, with ``content``'s
    fields over them (or ``content`` as the file's text). (path, the fields)."""
    key = f"{spec.methods[0].name}_seed1"
    ckpt = out / "checkpoints" / f"{key}.json"
    ckpt.parent.mkdir(parents=True, exist_ok=True)
    good = {"fingerprint": fingerprints(spec, out.parent)[key], "done": spec.window_cycles,
            "digest": "0" * 64}
    ckpt.write_text(content if isinstance(content, str) and content
                    else json.dumps({**good, **(content or {})}))
    return ckpt, good


def test_a_checkpoint_the_replay_does_not_reach_is_refused(tmp_path):
    spec = _tiny("fig4")
    method = spec.methods[0]
    out = tmp_path / spec.name
    _checkpoint(spec, out)
    with pytest.raises(ConfigError, match=r"the replay differs from the run checkpointed "
                                          r"at cycle 600 .*delete it"):
        run_one(spec, method, 1, out)


@pytest.mark.parametrize(("content", "why"), [
    ("garbage", "Expecting value"),
    ("[1]", "a JSON list, not an object"),
    ({"done": 10**9}, "done must be a cycle in 1..1799, digest a SHA-256"),
    ({"done": "abc"}, "done must be a cycle in 1..1799"),
    ({"digest": 5}, "digest a SHA-256"),
])
def test_a_checkpoint_this_runner_did_not_write_is_refused(tmp_path, content, why):
    # Ignored, the run would go unchecked (it replays from its start either way).
    spec = _tiny("fig4")
    method = spec.methods[0]
    out = tmp_path / spec.name
    ckpt, good = _checkpoint(spec, out, content)
    with pytest.raises(ConfigError) as err:
        run_one(spec, method, 1, out)
    assert str(err.value).startswith(f"{ckpt}: not a checkpoint of this run (")
    assert why in str(err.value) and str(err.value).endswith(
        "); delete it to play the run from its start")
    # One of other settings is no error: the run is played again, from its start.
    ckpt.write_text(json.dumps({**good, "fingerprint": "other", "done": "abc"}))
    assert run_one(spec, method, 1, out).cycles == spec.cycles


def test_a_checkpoint_refused_in_a_worker_is_one_line(tmp_path, capsys):
    """Through the process pool too: the parent says it in one line (no remote
    traceback), and the checkpoint is left for the user to look at."""
    spec_file = tmp_path / "mine.yaml"
    spec_file.write_text("title: t\nopponent: opp_a\nhours: 0.02\nwindow_minutes: 0.3\n"
                         "seeds: [1]\nmethods:\n  - {name: n, team: non-planning}\n")
    out = tmp_path / "out"
    ckpt, _ = _checkpoint(load_spec(spec_file), out)
    assert main(["experiment", str(spec_file), "--out", str(out), "--jobs", "2",
                 "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("psp-ros experiment: error: n_seed1: the replay differs from the "
                          "run checkpointed at cycle 180"), err
    assert len(err.splitlines()) == 1 and ckpt.exists()


@pytest.mark.parametrize(("content", "why"), [
    ('{"method": "n"', "Expecting"),  # cut short
    ("[1, 2]", "a JSON list, not an object"),
    ("EXTRA", "unknown extra"),
    ("MISSING", "missing rates"),
    ("RATES", "rates must be a list of numbers"),
    (b"\xff\xfe", "codec can't decode"),
    # Values a run does not give, under the run's own fingerprint (edited):
    ({"rates": [float("nan")] * 3}, "rates must be 3 finite numbers >= 0"),
    ({"rates": [1.0]}, "rates must be 3 finite numbers >= 0"),
    ({"cycles": -5}, "-5 cycles in windows of 120, where the spec plays 360 in windows of "
                     "120"),
    ({"seed": 7}, "it is the record of 'n' seed 7"),
    ({"score": "abc"}, "score must be two goal counts"),
    ({"theta": [1, 2]}, "theta must be none"),
    ({"decisions": -1}, "decisions must be none or a count"),
])
def test_a_damaged_run_record_is_refused_naming_its_file(tmp_path, capsys, content, why):
    spec_file = tmp_path / "mine.yaml"
    spec_file.write_text("title: t\nopponent: opp_a\nhours: 0.01\nwindow_minutes: 0.2\n"
                         "seeds: [1]\nmethods:\n  - {name: n, team: non-planning}\n")
    out = tmp_path / "out"
    argv = ["experiment", str(spec_file), "--out", str(out), "--jobs", "1", "--quiet"]
    assert main(argv) == 0
    record = out / "runs" / "n_seed1.json"
    good = json.loads(record.read_text())
    if isinstance(content, bytes):
        record.write_bytes(content)
    elif isinstance(content, dict):
        record.write_text(json.dumps({**good, **content}))
    elif content == "EXTRA":
        record.write_text(json.dumps({**good, "extra": 1}))
    elif content == "MISSING":
        record.write_text(json.dumps({k: v for k, v in good.items() if k != "rates"}))
    elif content == "RATES":
        record.write_text(json.dumps({**good, "rates": "abc"}))
    else:
        record.write_text(content)
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"psp-ros experiment: error: {spec_file}: {record}: not a "
                          f"finished run's record ("), err
    assert why in err and err.endswith("; delete it to play that run again\n")
    assert len(err.splitlines()) == 1


def test_missing_legacy_policy_says_what_to_run(tmp_path):
    spec = _tiny("fig6")
    # --out: the results root is not results/, so the command names where fig6 looks.
    with pytest.raises(ConfigError, match=r"run first, .*: psp-ros experiment "
                                          r"config/experiments/fig5.yaml --out "
                                          + re.escape(str(tmp_path / "fig5")) + "$"):
        run_experiment(spec, tmp_path / "fig6", jobs=1)


def test_a_replaced_start_policy_replays_the_runs_that_started_from_it(tmp_path):
    """fig6 starts from fig5's policies: when fig5 writes another one for a seed (it
    was run again), fig6's run of that seed is played again, not reused."""
    fig5 = replace(_tiny("fig5"), seeds=(1, 2))
    fig5 = replace(fig5, methods=tuple(m for m in fig5.methods if m.name == "psp"))
    run_experiment(fig5, tmp_path / "fig5", jobs=2)
    fig6 = _tiny("fig6")
    fig6 = replace(fig6, methods=fig6.methods[:1])  # psp-pool30, from fig5/psp
    first = run_experiment(fig6, tmp_path / "fig6", jobs=1)["psp-pool30_seed1"]
    run_file = tmp_path / "fig6" / "runs" / "psp-pool30_seed1.json"
    stamp = run_file.stat().st_mtime_ns
    assert run_experiment(fig6, tmp_path / "fig6", jobs=1)["psp-pool30_seed1"] == first
    assert run_file.stat().st_mtime_ns == stamp  # the same policy: reused
    policies = tmp_path / "fig5" / "policies"
    (policies / "psp_seed1.yaml").write_bytes((policies / "psp_seed2.yaml").read_bytes())
    again = run_experiment(fig6, tmp_path / "fig6", jobs=1)["psp-pool30_seed1"]
    assert run_file.stat().st_mtime_ns != stamp  # played again, from the new policy
    assert again.fingerprint != first.fingerprint
    assert json.loads(again.fingerprint)["start_policy"] != json.loads(first.fingerprint)[
        "start_policy"]
    # fig5's folder removed: nothing says the policy changed, so the run is kept.
    stamp = run_file.stat().st_mtime_ns
    for policy in policies.iterdir():
        policy.unlink()
    kept = run_experiment(fig6, tmp_path / "fig6", jobs=1)["psp-pool30_seed1"]
    assert kept == again and run_file.stat().st_mtime_ns == stamp


def test_all_four_specs_chain_and_write_their_outputs(tmp_path):
    """fig5 saves policies that fig6 reads; fig6's pool45 policy feeds fig7."""
    for name in SPECS:
        spec = _tiny(name)
        out = tmp_path / name
        results = run_experiment(spec, out, jobs=2)
        assert len(results) == len(spec.methods)
        summary = write_outputs(spec, results, out)
        assert set(summary["methods"]) == {m.name for m in spec.methods}
        assert (out / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
        with (out / "curves.csv").open() as f:
            rows = list(csv.DictReader(f))
        assert len(rows) == len(spec.methods) * 3  # 3 windows of one seed
        # One seed has no interval: empty cells, null in summary.json (not a zero width)
        with (out / "curves_mean.csv").open() as f:
            means = list(csv.DictReader(f))
        assert len(means) == len(spec.methods) * 3
        assert all(r["ci95_low"] == r["ci95_high"] == "" and r["seeds"] == "1" for r in means)
        written = json.loads((out / "summary.json").read_text())
        assert written["experiment"] == name
        for m in written["methods"].values():
            assert m["mean_ci95"] is m["start_ci95"] is m["end_ci95"] is m["final_ci95"] is None
    assert (tmp_path / "fig5" / "policies" / "psp_seed1.yaml").exists()
    # Finished runs are reused, not run again.
    runs = sorted((tmp_path / "fig4" / "runs").glob("*.json"))
    stamps = [p.stat().st_mtime_ns for p in runs]
    again = run_experiment(_tiny("fig4"), tmp_path / "fig4", jobs=1)
    assert len(again) == 2 and [p.stat().st_mtime_ns for p in runs] == stamps


def test_cli_experiment_and_report(tmp_path, capsys):
    out = tmp_path / "fig4"
    assert main(["experiment", "fig4", "--hours", "0.05", "--seeds", "1",
                 "--window-minutes", "1", "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "non-planning" in text and "random-plans" in text
    assert main(["report", str(tmp_path)]) == 0
    page = (tmp_path / "report.md").read_text()
    assert "| fig4 | non-planning |" in page and "fig4/fig4.png" in page


def test_method_validation():
    with pytest.raises(ConfigError, match="method name 'a b': use letters, digits"):
        Method("a b", "psp", "plans/pool30")
    with pytest.raises(ConfigError, match="non-planning takes no pool"):
        Method("np", "non-planning", "plans/pool30")
    spec = load_spec("fig4")
    with pytest.raises(ConfigError, match="method names must be distinct, got non-planning"):
        replace(spec, methods=(spec.methods[0], spec.methods[0]))


@pytest.mark.parametrize("window", [1, 7, 50])
def test_rates_from_goal_cycles_equal_the_windowed_rate(window: int) -> None:
    # A goal at cycle c is in the score after step c: the runner's WindowedRate.
    goals = [1, 7, 8, 49, 50, 51, 99, 100, 140, 150]
    rate = WindowedRate(window)
    for step in range(1, 151):
        rate.update(sum(1 for c in goals if c <= step))
    assert rates_from_goals(goals, 150, window) == rate.rates
    assert len(rates_from_goals(goals, 149, 50)) == 2  # a partial window is left out


def test_a_learning_run_is_stale_under_other_features_or_learner_settings(monkeypatch,
                                                                         tmp_path):
    from psp_ros.experiments import runner

    spec = ExperimentSpec("f", "t", "opp_a", (Method("psp", "psp", "plans/pool30"),
                                              Method("rnd", "random-plans", "plans/pool30")))
    psp, rnd = spec.methods

    def fp(spec: ExperimentSpec, method: Method) -> str:
        return runner.fingerprint(spec, method, 1, tmp_path)

    before = fp(spec, psp), fp(spec, rnd)
    assert json.loads(before[0])["features"] == runner.FEATURE_DEFINITION
    monkeypatch.setattr(runner, "FEATURE_DEFINITION", "psp-features/v99: other")
    # theta means something else now: the psp run must be replayed; random choice
    # ignores the features, so its run stays valid.
    assert fp(spec, psp) != before[0]
    assert fp(spec, rnd) == before[1]
    # The same for the learner settings of the spec.
    tuned = replace(spec, learning={"step_size": 1.0})
    assert fp(tuned, psp) != fp(spec, psp)
    assert fp(tuned, rnd) == fp(spec, rnd)


def test_runs_played_under_changed_settings_are_refused_not_mixed():
    # A run reads config/ when it starts: one started after learning.yaml was edited
    # carries another fingerprint than the experiment computed at its start.
    from psp_ros.experiments.runner import RunResult, refuse_mixed_settings

    spec = ExperimentSpec("f", "t", "opp_a", (Method("psp", "psp", "plans/pool30"),),
                          seeds=(1, 2))

    def run(seed: int, fp: str) -> RunResult:
        return RunResult("psp", seed, 10, 5, [1.0, 2.0], [0, 0], [0.0] * 3, 4, 1.0, fp)

    same = {"psp_seed1": run(1, "old"), "psp_seed2": run(2, "old")}
    expected = {"psp_seed1": "old", "psp_seed2": "old"}
    refuse_mixed_settings(spec, same, expected)
    mixed = {"psp_seed1": run(1, "old"), "psp_seed2": run(2, "new")}
    with pytest.raises(ConfigError, match=r"changed while the experiment ran.*psp_seed2.*again"):
        refuse_mixed_settings(spec, mixed, expected)


def test_distributed_runs_under_changed_settings_are_refused_too(tmp_path, monkeypatch):
    # The distributed runner plays its runs one after another; one started after
    # config/ changed must not be averaged with the earlier ones either.
    from psp_ros.experiments.runner import RunResult
    from psp_ros.launch import experiment as distributed

    spec = ExperimentSpec("f", "t", "opp_a", (Method("random", "random-plans", "plans/pool30"),),
                          seeds=(1, 2))
    played: list[int] = []

    def fake_run(spec, method, seed, out, *args, **kwargs):
        played.append(seed)
        fp = distributed.fingerprint(spec, method, seed, out.parent) if seed == 1 \
            else "edited meanwhile"
        return RunResult(method.name, seed, 10, 5, [1.0, 2.0], [0, 0], None, None, 1.0, fp)

    monkeypatch.setattr(distributed, "run_one_distributed", fake_run)
    with pytest.raises(ConfigError, match=r"changed while the experiment ran.*random_seed2"):
        distributed.run_experiment_distributed(spec, tmp_path / "f")
    assert played == [1, 2]


@pytest.mark.parametrize(("spec_window", "hours", "window", "expected"), [
    (15.0, None, None, None),   # nothing overridden
    (15.0, 1.0, None, None),    # 60 min runs hold the 15-min window
    (15.0, 0.5, None, None),    # two windows: a curve of two points
    (15.0, 0.25, None, 3.75),   # exactly one window: a curve of one point, so a quarter
    (15.0, 0.1, None, 1.5),     # 6 min runs: a quarter of the run
    (15.0, 0.1, 2.0, 2.0),      # the user chose
])
def test_a_run_shortened_below_the_window_gets_a_quarter_of_it(spec_window, hours, window,
                                                              expected):
    from psp_ros.cli.experiment import fitted_window

    got, note = fitted_window(spec_window, hours, window)
    assert got == (pytest.approx(expected) if expected is not None else None)
    assert (note is not None) == (window is None and expected is not None)
    if note:
        assert "--window-minutes" in note and "15-min window" in note


def test_hours_alone_shortens_a_spec_below_its_window(tmp_path, capsys):
    spec = config_dir() / "experiments" / "fig4.yaml"
    assert main(["experiment", str(spec), "--hours", "0.01", "--seeds", "1", "--jobs", "1",
                 "--out", str(tmp_path), "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert "note: runs of 0.6 simulated min are shorter than the spec's 15-min window: " \
           "averaging over 0.15 min" in err
    assert "+-" not in out and "(one seed: no confidence interval" in out
    assert " last 0.15 min " in out  # the last quarter of the run: one window
    assert (tmp_path / "curves.csv").is_file()
    assert not (tmp_path / "checkpoints").exists()  # every run finished: nothing to resume


def test_a_run_writes_its_policy_in_its_own_folder_only(tmp_path):
    """--out NAME other than the spec's: the policies stay in it, and another folder
    named like the spec (an earlier fig5 under the same root) is left alone."""
    spec = _tiny("fig5")
    psp = next(m for m in spec.methods if m.team == "psp")
    other = tmp_path / "fig5" / "policies" / "psp_seed1.yaml"
    other.parent.mkdir(parents=True)
    other.write_text("an earlier run's policy\n")
    run_one(spec, psp, 1, tmp_path / "my_try")
    assert (tmp_path / "my_try" / "policies" / "psp_seed1.yaml").exists()
    assert other.read_text() == "an earlier run's policy\n"


def test_a_note_says_when_runs_are_too_short_for_theta_to_move(tmp_path):
    """config/learning.yaml updates theta every 3000 steps, one step a cycle. By hand:
    fig5 in 0.05 h is 1800 cycles, no update; fig6 from its policies, 1800 more, reaches
    step 3000 (issue 31's chained run, whose theta moved); in 0.03 h (1080 cycles) it
    stops at step 2880."""
    from psp_ros.cli.experiment import theta_stays_note
    from psp_ros.cli.main import main

    def note(name, hours):
        spec = load_spec(name).scaled(hours=hours, seeds=1, window_minutes=1)
        runs = [(m, s) for m in spec.methods for s in spec.seeds]
        return theta_stays_note(spec, runs, tmp_path)

    tail = ("and theta is updated every 3,000 (update_every): the first update would come "
            "at step 3,000, so theta will not move and psp plays as planning without "
            "learning")
    assert note("fig5", 0.05) == f"method psp: a run of 1,800 cycles is 1,800 learner steps, {tail}"
    assert note("fig5", 0.1) is None
    assert note("fig4", 0.05) is None  # no psp
    policy = tmp_path / "fig5" / "policies" / "psp_seed1.yaml"
    policy.parent.mkdir(parents=True)
    assert main(["match", "--home", "psp", "--seed", "1", "--seconds", "180", "--quiet",
                 "--policy-out", str(policy)]) == 0  # 1800 steps, as fig5's run
    assert note("fig6", 0.05) is None
    assert note("fig6", 0.03) == (
        f"methods psp-pool30, psp-pool45: a run of 1,080 cycles is 1,080 learner steps after "
        f"the legacy policy's 1,800, {tail}")


def test_a_note_says_when_the_window_leaves_the_end_of_a_run_out():
    from psp_ros.cli.experiment import tail_note

    # 18 min in 7-min windows: 2 windows, the last 4 min in none (curves.csv ends at
    # 14 min while the run went on)
    note = tail_note(load_spec("fig4").scaled(hours=0.3, seeds=1, window_minutes=7))
    assert note == ("7-min windows do not divide runs of 18 simulated min: the last 4 min "
                    "of each run are in no window (--window-minutes to choose one that "
                    "divides it)")
    assert tail_note(load_spec("fig4").scaled(hours=0.3, seeds=1, window_minutes=6)) is None
    assert tail_note(load_spec("fig4")) is None  # 20 h in 15-min windows


def test_the_report_gives_the_command_of_a_shortened_run():
    from psp_ros.experiments.report import reproduce_command

    full = {"experiment": "fig5", "hours": 20.0, "seeds": [1, 2, 3, 4, 5],
            "window_minutes": 15.0}
    assert reproduce_command(full) == "psp-ros experiment config/experiments/fig5.yaml"
    short = {"experiment": "fig5", "hours": 0.5, "seeds": [1, 2], "window_minutes": 3.0}
    assert reproduce_command(short) == ("psp-ros experiment config/experiments/fig5.yaml "
                                        "--hours 0.5 --seeds 2 --window-minutes 3")
