"""``psp-ros report``: the reproduce column gives back the command that was run, and one
seed shows no confidence interval."""

import json

from psp_ros.cli.main import main
from psp_ros.experiments.report import reproduce_command, results_table

METHOD = {"seeds": 1, "start": 2.0, "start_ci95": None, "end": 3.333, "end_ci95": None,
          "final": 3.1, "final_ci95": None, "final_hours": 5.0, "rise": 1.3,
          "fluctuation": 0.5, "hours_to_90": 1.0}
# summary.json's intervals: null for one seed, here no spread for more
CI = {False: {}, True: {"start_ci95": 0.0, "end_ci95": 0.0, "final_ci95": 0.0}}


def _summary(name: str, seeds: list[int], **extra) -> dict:
    return {"experiment": name, "title": name, "opponent": "opp_a", "hours": 20.0,
            "window_minutes": 15.0, "seeds": seeds,
            "methods": {"psp": {**METHOD, "seeds": len(seeds), **CI[len(seeds) > 1]}},
            "paper": {}, **extra}


def test_the_command_of_a_custom_spec_run_distributed_with_overrides(tmp_path):
    spec = tmp_path / "specs" / "my try.yaml"
    exp = _summary("my try", [1], invocation={
        "spec": str(spec), "mode": "distributed",
        "options": {"hours": 0.1, "seeds": 1, "window_minutes": None,
                    "players_per_process": 1}})
    assert reproduce_command(exp) == (
        f"psp-ros experiment '{spec}' --hours 0.1 --seeds 1 --mode distributed "
        f"--players-per-process 1")


def test_a_spec_under_the_working_directory_is_named_from_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exp = _summary("mine", [1, 2], invocation={
        "spec": str(tmp_path / "specs" / "mine.yaml"), "mode": "headless",
        "options": {"hours": None, "seeds": None, "window_minutes": 2.0}})
    assert reproduce_command(exp) == "psp-ros experiment specs/mine.yaml --window-minutes 2"


def test_old_summaries_still_report(tmp_path):
    # Written before the command was recorded: a spec of config/experiments ...
    fig5 = _summary("fig5", [1, 2], hours=0.5)
    assert reproduce_command(fig5) == ("psp-ros experiment config/experiments/fig5.yaml "
                                       "--hours 0.5 --seeds 2")
    # ... run distributed (its folder holds every run's distributed/ folder),
    for seed in (1, 2):
        (tmp_path / "fig5" / "distributed" / f"psp_seed{seed}").mkdir(parents=True)
    assert reproduce_command(fig5, tmp_path / "fig5").endswith("--seeds 2 --mode distributed")
    # ... and a custom spec, whose path nothing says: no command is invented.
    custom = _summary("mine", [1])
    assert reproduce_command(custom) is None
    table = results_table([custom])
    assert "spec not recorded (no config/experiments/mine.yaml)" in table
    assert "config/experiments/mine.yaml`" not in table


def test_one_seed_has_no_interval_in_the_table():
    one = results_table([_summary("fig5", [1])])
    assert "| 3.33 (1 seed) | 3.10 (5 h, 1 seed) |" in one and "±" not in one.split("\n")[2]
    two = results_table([_summary("fig5", [1, 2])])
    assert "| 3.33 ± 0.00 | 3.10 ± 0.00 (5 h) |" in two


def test_a_run_records_its_command_for_the_report(tmp_path, capsys):
    spec = tmp_path / "mine.yaml"
    spec.write_text("title: t\nopponent: opp_a\nhours: 0.01\nwindow_minutes: 0.2\n"
                    "seeds: [1, 2]\nmethods:\n  - {name: n, team: non-planning}\n")
    out = tmp_path / "results" / "mine"
    assert main(["experiment", str(spec), "--seeds", "1", "--hours", "0.005", "--out",
                 str(out), "--jobs", "1", "--quiet"]) == 0
    recorded = json.loads((out / "summary.json").read_text())["invocation"]
    assert recorded == {"spec": str(spec.resolve()), "mode": "headless",
                        "options": {"hours": 0.005, "seeds": 1, "window_minutes": None,
                                    "out": str(out)}}
    page_path = tmp_path / "page.markdown"  # any file name: --out is not held to .md
    assert main(["report", str(tmp_path / "results"), "--out", str(page_path)]) == 0
    page = page_path.read_text()
    # --out is part of it: a policy_from chain finds its sources beside it
    assert (f"| `psp-ros experiment {spec.resolve()} --hours 0.005 --seeds 1 --out {out}` |"
            in page)
    assert "| mine | n |" in page and "1 seed)" in page
    assert "1 seed x 0.3 min against opp_a." in page  # 0.005 h
    # The experiment's own folder (its --out) is a page of its own, figure beside it.
    assert main(["report", str(out)]) == 0
    own = (out / "report.md").read_text()
    assert "| mine | n |" in own and "![mine](mine.png)" in own
    assert capsys.readouterr().out.endswith(f"wrote {out / 'report.md'}\n")


def test_a_folder_without_any_summary_says_where_it_looked(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"psp-ros report: error: {tmp_path}: no summary.json in it or in its sub-folders; "
        f"run 'psp-ros experiment' first\n")


def test_a_damaged_summary_is_one_error_naming_it(tmp_path, capsys):
    good = tmp_path / "fig5"
    good.mkdir()
    (good / "summary.json").write_text(json.dumps(_summary("fig5", [1, 2])))
    bad = tmp_path / "mine" / "summary.json"
    bad.parent.mkdir()
    for text, why in [
            ("{\"experiment\": ", "not readable as JSON (Expecting value: line 1 column 16 "
                                 "(char 15)); run its spec again, or move it out of the way"),
            ("[1, 2]", "a JSON list, not a summary; run its spec again, or move it out of "
                       "the way"),
            (json.dumps({**_summary("mine", [1]), "methods": "x"}),
             "not the summary a psp-ros experiment run writes (a value of the wrong kind: "
             "'str' object has no attribute 'items'); run its spec again, or move it out "
             "of the way"),
            (json.dumps({k: v for k, v in _summary("mine", [1]).items() if k != "title"}),
             "not the summary a psp-ros experiment run writes (no 'title'); run its spec "
             "again, or move it out of the way")]:
        bad.write_text(text)
        assert main(["report", str(tmp_path)]) == 2
        assert capsys.readouterr().err == f"psp-ros report: error: {bad}: {why}\n"
        assert not (tmp_path / "report.md").exists()
    # A summary that is no experiment's (a launched match's run folder): left out, said.
    bad.write_text(json.dumps({"event": "match_summary", "cycles": 3000}))
    assert main(["report", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert err == (f"psp-ros report: warning: {bad} left out: not an experiment's or a "
                   f"plan-values run's summary\n")
    assert "## fig5" in (tmp_path / "report.md").read_text()
