"""Mistakes in an experiment spec or its options: one line that names the file and the
value, says what to do, and comes before anything is printed or run."""

import json
import shlex

import pytest

from psp_ros.cli.main import main
from psp_ros.config import ConfigError
from psp_ros.experiments.runner import start_policy
from psp_ros.experiments.spec import ExperimentSpec, Method, load_spec

HEAD = "title: t\nopponent: opp_a\nhours: 0.01\nwindow_minutes: 0.2\nseeds: [1]\n"
ONE = "methods:\n  - {name: n, team: non-planning}\n"


def _experiment(tmp_path, capsys, text: str, *options: str) -> tuple[str, str]:
    """Run ``psp-ros experiment`` on a spec holding ``text``; expects exit code 2 and
    no output folder, and returns (the spec's path, stderr)."""
    spec = tmp_path / "mine.yaml"
    spec.write_text(text)
    out = tmp_path / "results" / "mine"
    assert main(["experiment", str(spec), "--out", str(out), "--jobs", "1", "--quiet",
                 *options]) == 2
    std, err = capsys.readouterr()
    assert std == "", "nothing is printed before the mistake is reported"
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    return str(spec), err


@pytest.mark.parametrize(("text", "needle"), [
    ("title: t\nopponent: opp_a\nmethods: []\n",
     "the spec needs at least one method under 'methods:', got none"),
    ("title: t\nopponent: opp_a\nmethods:\n  - {name: n, team: non-planning}\n"
     "  - {name: n, team: non-planning}\n",
     "method names must be distinct, got n more than once"),
    ("title: t\nopponent: opp_a\nhours: 0\n" + ONE, "hours must be > 0, got 0"),
    # The learner overrides are checked with the spec, even when no psp method reads them.
    (HEAD + ONE + "learning: [step_size, 3000]\n",
     "learning: expected keys of config/learning.yaml to override (e.g. learning: "
     "{step_size: 5000.0}), got list ['step_size', 3000]"),
    (HEAD + ONE + "learning: {step_sise: 3000.0}\n",
     "learning: unknown key 'step_sise' (did you mean 'step_size'?)"),
    (HEAD + ONE + "learning: {gamma: 1.5}\n", "learning: gamma must be in [0, 1), got 1.5"),
    (HEAD + "methods:\n  - {name: p, team: psp, pool: plans/pool30, reset_trace: true}\n",
     "methods[0]: method p: reset_trace needs a policy_from (it restarts the trace of "
     "the policy"),

    ("title: t\nopponent: opp_a\nseeds: [1, 2, 1]\n" + ONE,
     "seeds must be distinct, got [1, 2, 1] (1 more than once)"),
    ("title: t\nopponent: opp_a\nseeds: []\n" + ONE, "seeds must list at least one seed"),
    ("title: t\nopponent: opp_a\nseeds: [-1]\n" + ONE, "seeds must be >= 0, got [-1]"),
    ("title: t\nopponent: opp_a\nhours: 0.1\nwindow_minutes: 30\n" + ONE,
     "window_minutes 30 is longer than a run (hours 0.1 = 6 simulated min): set "
     "window_minutes to at most 6 (1.5 gives the curve 4 points) or hours to at least 0.5"),
    ("title: t\nopponent: opp_a\nmethods:\n  - {name: x, team: psp}\n",
     "methods[0]: method x: psp needs a pool"),
])
def test_a_wrong_value_names_the_file_and_the_value(tmp_path, capsys, text, needle):
    spec, err = _experiment(tmp_path, capsys, text)
    assert f"psp-ros experiment: error: {spec}: {needle}" in err


def test_a_wrong_key_still_names_the_file_once(tmp_path):
    spec = tmp_path / "mine.yaml"
    spec.write_text("title: t\nopponent: opp_a\nhour: 1\n" + ONE)
    with pytest.raises(ConfigError, match=r"^[^ ]*mine\.yaml: unknown key 'hour' "
                                          r"\(did you mean 'hours'\?\)") as info:
        load_spec(spec)
    assert str(info.value).count("mine.yaml") == 1


@pytest.mark.parametrize(("text", "needle"), [
    (HEAD.replace("opp_a", "opp_q") + ONE,
     "opponent 'opp_q' is not a team (did you mean 'opp_b'?); valid teams: idle, "
     "non-planning, opp_a, opp_b"),
    (HEAD + "methods:\n  - {name: r, team: random-plans, pool: plans/nopool}\n",
     "method r: no plan pool 'plans/nopool' ("),
    (HEAD + "methods:\n  - {name: p, team: psp, pool: plans/pool30, "
            "policy_from: {experiment: fig5, method: nomethod}}\n",
     "method p starts from the policy of fig5/nomethod, but fig5 "
     "(config/experiments/fig5.yaml) has no method 'nomethod'; its methods: psp, "
     "random-plans, non-planning: name one of them in policy_from"),
    (HEAD + "methods:\n  - {name: p, team: psp, pool: plans/pool30, "
            "policy_from: {experiment: fig5, method: random-plans}}\n",
     "but fig5's method random-plans is random-plans, which learns no policy; its psp "
     "methods: psp"),
    (HEAD + "methods:\n  - {name: p, team: psp, pool: plans/pool30, "
            "policy_from: {experiment: nothere, method: psp}}\n",
     "method p starts from the policy of nothere/psp, but there is no experiment spec "
     "'nothere' (no config/experiments/nothere.yaml, and no results in "),
    (HEAD + "methods:\n  - {name: p, team: psp, pool: plans/pool30, "
            "policy_from: {experiment: fig5, method: psp}}\n",
     "psp_seed1.yaml does not exist; run first, with the same seeds: "
     "psp-ros experiment config/experiments/fig5.yaml --out "),  # ROOT/fig5, pasted as is
])
def test_a_spec_that_cannot_run_is_refused_before_the_header(tmp_path, capsys, text,
                                                            needle):
    spec, err = _experiment(tmp_path, capsys, text)
    assert f"psp-ros experiment: error: {spec}: " in err and needle in err
    if "nothere" in needle:
        assert "known specs: fig4, fig5, fig5_seeds6_10, fig6, fig7" in err


def test_a_policy_from_another_spec_names_the_spec_its_results_record(tmp_path):
    """Results of a spec outside config/experiments record it: a later spec starting
    from them is told to run that spec, and which methods it has."""
    mine = tmp_path / "my specs" / "base.yaml"  # a space: the command quotes it once
    mine.parent.mkdir()
    mine.write_text(HEAD + "methods:\n  - {name: learner, team: psp, pool: plans/pool30}\n")
    (tmp_path / "results" / "base").mkdir(parents=True)
    (tmp_path / "results" / "base" / "summary.json").write_text(json.dumps(
        {"experiment": "base", "invocation": {"spec": str(mine), "mode": "headless",
                                              "options": {}}}))
    wrong = Method("p", "psp", "plans/pool30", policy_from=_source("base", "psp"))
    with pytest.raises(ConfigError, match=r"base \('.*my specs/base\.yaml'\) has no "
                                          r"method 'psp'; its methods: learner"):
        start_policy(wrong, 1, tmp_path / "results")
    right = Method("p", "psp", "plans/pool30", policy_from=_source("base", "learner"))
    with pytest.raises(ConfigError) as missing:
        start_policy(right, 1, tmp_path / "results")
    head, command = str(missing.value).split("seeds: ")
    assert "learner_seed1.yaml does not exist; run first, with the same " in head
    assert shlex.split(command) == ["psp-ros", "experiment", str(mine), "--out",
                                    str(tmp_path / "results" / "base")]


def test_a_policy_from_an_unfinished_experiment_says_to_finish_it(tmp_path):
    (tmp_path / "results" / "quick5" / "checkpoints").mkdir(parents=True)  # begun only
    method = Method("p", "psp", "plans/pool30", policy_from=_source("quick5", "psp"))
    with pytest.raises(ConfigError, match=r"quick5 has not finished: no psp_seed1\.yaml "
                                          r"and no summary\.json in .*results/quick5/: run "
                                          r"its spec with --out .*results/quick5 first"):
        start_policy(method, 1, tmp_path / "results")


def test_an_experiment_may_play_idle_headless_or_distributed(tmp_path):
    # idle is a team (eleven players standing still): the reference an opponent's
    # defending is measured against
    from psp_ros.experiments.runner import plan_runs

    spec = ExperimentSpec("t", "t", "idle", (Method("n", "non-planning"),), hours=0.01,
                          window_minutes=0.2, seeds=(1,))
    _, finished, todo = plan_runs(spec, tmp_path / "results" / "t")
    assert finished == {} and [(m.name, s) for m, s in todo] == [("n", 1)]


def _source(experiment: str, method: str):
    from psp_ros.experiments.spec import PolicySource

    return PolicySource(experiment, method)


@pytest.mark.parametrize(("options", "needle"), [
    (["--hours", "0.1", "--window-minutes", "30"],
     "--window-minutes 30 is longer than a run (--hours 0.1 = 6 simulated min): use at "
     "most 6 (1.5 gives the curve 4 points), or leave it out to get that"),
    (["--window-minutes", "1"],
     "--window-minutes 1 is longer than a run (mine.yaml's hours 0.01 = 0.6 simulated "
     "min): use at most 0.6"),
])
def test_a_window_option_longer_than_a_run_says_what_fits(tmp_path, capsys, options,
                                                         needle):
    _, err = _experiment(tmp_path, capsys, HEAD + ONE, *options)
    assert f"psp-ros experiment: error: {needle}" in err


def test_more_seeds_than_the_spec_lists_are_refused(tmp_path, capsys):
    spec, err = _experiment(tmp_path, capsys, HEAD.replace("[1]", "[1, 2]") + ONE,
                            "--seeds", "5")
    assert (f"psp-ros experiment: error: --seeds 5: {spec} lists 2 seeds (1, 2); --seeds "
            "takes the first N of them: add seeds to its seeds: list to run more") in err


def test_one_method_and_one_seed_are_singular(tmp_path, capsys):
    spec = tmp_path / "mine.yaml"
    spec.write_text(HEAD + ONE)
    assert main(["experiment", str(spec), "--out", str(tmp_path / "mine"), "--jobs", "1",
                 "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "mine: 1 method x 1 seed, 0.01 simulated h each" in out
    assert "(one seed: no confidence interval)" in out


def test_an_experiment_spec_built_in_code_is_checked_too():
    with pytest.raises(ConfigError, match="at least one method"):
        ExperimentSpec("f", "t", "opp_a", ())


def test_a_start_policy_the_spec_s_learner_cannot_continue_is_refused_up_front(
        tmp_path, capsys):
    """A policy whose trace was kept per cycle, continued by a learner that keeps it per
    decision, needs reset_trace: said before the header, with what to change."""
    from psp_ros.config import config_dir
    from psp_ros.learning import PoolIdentity, PSPLearner, load_learner_config, save_checkpoint
    from psp_ros.plans.features import FEATURE_DEFINITION

    policy = tmp_path / "results" / "fig5" / "policies" / "psp_seed1.yaml"
    policy.parent.mkdir(parents=True)
    learner = PSPLearner(load_learner_config(config_dir() / "learning.yaml"), seed=1)
    assert learner.config.time_index == "cycle"
    save_checkpoint(policy, learner, pool=PoolIdentity("pool30", "0" * 64),
                    feature_definition=FEATURE_DEFINITION)
    method = "  - {name: p, team: psp, pool: plans/pool30, " \
             "policy_from: {experiment: fig5, method: psp}"
    _, err = _experiment(tmp_path, capsys, HEAD + "learning: {time_index: decision}\n"
                         "methods:\n" + method + "}\n")
    assert f"method p, seed 1: {policy}: its trace z, Delta and t were accumulated with " \
           f"time_index='cycle', and this run's is 'decision': restart them" in err


def test_an_empty_learning_key_overrides_nothing(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(HEAD + ONE + "learning:\n")
    loaded = load_spec(spec)
    assert loaded.learning == {}
    assert loaded.learner_config() == ExperimentSpec(
        "t", "t", "opp_a", loaded.methods, hours=0.01, window_minutes=0.2).learner_config()


def test_an_out_folder_of_another_experiment_is_refused(tmp_path, capsys):
    # Its runs, policies and summary would be replaced (and a spec starting from its
    # policies broken), before anything is played.
    spec = tmp_path / "mine.yaml"
    spec.write_text(HEAD + ONE)
    out = tmp_path / "results" / "other"
    (out / "runs").mkdir(parents=True)
    summary = json.dumps({"experiment": "other", "title": "someone else's"})
    (out / "summary.json").write_text(summary)
    (out / "runs" / "n_seed1.json").write_text("{}")
    assert main(["experiment", str(spec), "--out", str(out), "--jobs", "1", "--quiet"]) == 2
    std, err = capsys.readouterr()
    assert std == "" and err.strip() == (
        f"psp-ros experiment: error: {spec}: --out {out}: holds the results of experiment 'other', "
        f"not 'mine'; running 'mine' there would replace them: give it its own folder "
        f"(results/mine by default)")
    assert (out / "summary.json").read_text() == summary
    assert sorted(p.name for p in out.rglob("*")) == ["n_seed1.json", "runs", "summary.json"]
