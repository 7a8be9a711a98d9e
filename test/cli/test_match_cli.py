"""The real ``psp-ros`` entry point with tiny budgets (smoke tests that check output)."""

import json
import re

import pytest

from psp_ros.cli.main import main
from psp_ros.config import config_dir
from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config


def test_match_prints_the_score_and_rates(capsys, tmp_path):
    png = tmp_path / "end.png"
    assert main(["match", "--seconds", "30", "--seed", "2", "--quiet", "--render", str(png)]) == 0
    out = capsys.readouterr().out
    match = Match("non-planning", "opp_a", load_sim_config(), 2)
    match.run(300)  # 30 s
    left, right = match.referee.score
    lines = out.splitlines()
    assert lines[0] == f"non-planning {left} - {right} opp_a   (30 s simulated, seed 2, headless)"
    assert lines[1] == (f"goals per 100 s: non-planning {left * 100 / 30:.2f}, "
                        f"opp_a {right * 100 / 30:.2f}")
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_match_replay_writes_a_gif(capsys, tmp_path, monkeypatch):
    from psp_ros.cli import match as match_cli

    calls: list[int] = []  # what the replay's progress bar is given, frame by frame
    real = match_cli.render_gif

    def spy(*args, progress=None, **kwargs):
        assert progress is not None, "match --replay renders without a progress callback"
        return real(*args, progress=lambda done: (calls.append(done), progress(done)),
                    **kwargs)

    monkeypatch.setattr(match_cli, "render_gif", spy)
    gif = tmp_path / "r.gif"
    assert main(["match", "--seconds", "4", "--quiet", "--replay", str(gif),
                 "--replay-seconds", "2"]) == 0
    assert gif.read_bytes()[:3] == b"GIF"
    frames = int(re.search(r"replay: .* \((\d+) frames\)", capsys.readouterr().out)[1])
    assert calls == list(range(1, frames + 1))


def test_unknown_team_is_a_clear_error(capsys):
    assert main(["match", "--home", "brazil", "--seconds", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "unknown team 'brazil'" in err and "opp_a" in err
    assert "Traceback" not in err


def test_bad_number_is_rejected_by_argparse(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["match", "--seconds", "nan"])
    assert exc.value.code == 2
    assert "expected a number > 0" in capsys.readouterr().err


def test_bad_config_file_names_the_key(capsys, tmp_path):
    cfg = tmp_path / "sim.yaml"
    cfg.write_text("physics:\n  ball_decay: 1.5\n")
    assert main(["match", "--seconds", "1", "--quiet", "--config", str(cfg)]) == 2
    assert "ball_decay must be in (0, 1)" in capsys.readouterr().err


def test_bench_headless_ends_with_one_json_line(capsys):
    assert main(["bench", "headless", "--seconds", "5"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    figures = json.loads(last)
    assert figures["match_cycles_per_s"] > 0 and figures["world_cycles_per_s"] > 0


def test_bench_distributed_refuses_an_unknown_team_before_any_graph_runs(capsys, monkeypatch):
    from psp_ros.cli import bench_distributed

    def must_not_run(*args, **kwargs):
        raise AssertionError("a graph was launched")

    monkeypatch.setattr(bench_distributed, "measure", must_not_run)
    assert main(["bench", "distributed", "--away", "opp_c"]) == 2
    err = capsys.readouterr().err
    assert "unknown team 'opp_c'" in err and "Traceback" not in err, err


def test_plan_stats_list_every_started_plan(capsys):
    assert main(["match", "--home", "random-plans", "--seconds", "120", "--seed", "1",
                 "--quiet", "--plan-stats"]) == 0
    out = capsys.readouterr().out
    assert "theta" not in out  # planning without learning has none to show
    table = out[out.index("plan ") :].splitlines()
    assert table[0].split()[:2] == ["plan", "runs"]
    rows = [line.split() for line in table[1:] if line.strip()]
    assert rows and all(int(r[1]) >= 1 for r in rows)
    for r in rows:  # the shares of a plan's endings add up to one
        assert abs(sum(float(x) for x in r[2:]) - 1.0) < 0.02


def test_theta_is_held_fixed_where_learning_would_move_it(capsys, tmp_path):
    # A learner whose update would come after 100 cycles: with --theta it never does.
    fast = tmp_path / "fast.yaml"
    fast.write_text("update_every: 100\n")
    argv = ["match", "--home", "psp", "--seconds", "120", "--seed", "3", "--quiet",
            "--learning", str(fast)]
    assert main(argv) == 0
    learned = capsys.readouterr().out
    assert "theta [+0.000, +0.000, +0.000]" not in learned  # 12 updates moved it
    assert main([*argv, "--theta=-4,-2.5,1"]) == 0  # (a leading "-" needs the "=")
    assert "theta [-4.000, -2.500, +1.000]; endings" in capsys.readouterr().out


@pytest.mark.parametrize(("extra", "message"), [
    (["--home", "random-plans", "--theta", "1,2,3"], "--theta needs --home psp"),
    (["--home", "psp", "--theta", "1,2"], "--theta needs 3 weights"),
    (["--home", "psp", "--theta", "1,2,3", "--policy-out", "p.yaml"], "takes no --policy-in"),
])
def test_bad_theta_use_is_a_one_line_error(capsys, extra, message):
    assert main(["match", "--seconds", "1", "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_theta_that_is_not_numbers_is_rejected_by_argparse(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["match", "--home", "psp", "--theta", "1,inf,2"])
    assert exc.value.code == 2
    assert "expected finite numbers" in capsys.readouterr().err


@pytest.mark.parametrize(("option", "path", "needle"), [
    ("--policy-out", "{tmp}/no/such/theta.yaml", "no folder '{tmp}/no/such' (create it first)"),
    ("--policy-out", "{tmp}/theta.txt", "expected a .yaml / .yml file"),
    ("--render", "{tmp}/end.txt", "expected a .png / .svg / .pdf / .jpg / .jpeg file"),
    ("--render", "{tmp}/missing/end.png", "no folder '{tmp}/missing' (create it first)"),
    ("--replay", "{tmp}/r.mp4", "expected a .gif / .apng / .png file"),
])
def test_an_output_that_cannot_be_written_is_refused_before_the_match(
        capsys, tmp_path, option, path, needle):
    path = path.format(tmp=tmp_path)
    # 10 simulated hours: refused at once or this test would take minutes.
    assert main(["match", "--home", "psp", "--seconds", "36000", "--quiet",
                 option, path]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"psp-ros match: error: {option} {path}: " \
                          f"{needle.format(tmp=tmp_path)}"


@pytest.mark.parametrize(("extra", "message"), [
    (["--reset-trace"], "--reset-trace needs --home psp (only psp learns; non-planning does "
                        "not)"),
    (["--home", "random-plans", "--reset-trace"],
     "--reset-trace needs --home psp (only psp learns; random-plans does not)"),
    (["--home", "random-plans", "--learning", "config/learning.yaml"],
     "--learning needs --home psp (only psp learns; random-plans does not)"),
    (["--home", "random-plans", "--policy-in", "p.yaml"],
     "--policy-in needs --home psp (only psp learns; random-plans does not)"),
    (["--policy-out", "p.yaml"], "--policy-out needs --home psp (only psp learns; "
                                 "non-planning does not)"),
    (["--pool", "plans/pool30"], "--pool needs a planning home team (--home psp or "
                                 "random-plans), not non-planning"),
    (["--plan-stats"], "--plan-stats needs a planning home team (--home psp or random-plans), "
                       "not non-planning"),
    (["--home", "psp", "--reset-trace"], "--reset-trace needs --policy-in (it keeps a saved "
                                         "policy's theta and restarts its trace)"),
])
def test_an_option_the_home_team_would_ignore_is_refused(capsys, extra, message):
    # 10 simulated hours: refused at once or this test would take minutes.
    assert main(["match", "--seconds", "36000", "--quiet", *extra]) == 2
    assert capsys.readouterr().err.strip() == f"psp-ros match: error: {message}"


@pytest.mark.parametrize(("extra", "message"), [
    (["--home", "nonplanning"], "--home: unknown team 'nonplanning' (did you mean "
                                "'non-planning'?); valid teams: idle, non-planning, opp_a, "
                                "opp_b, psp, random-plans"),
    (["--away", "opp-b"], "--away: unknown team 'opp-b' (did you mean 'opp_b'?); valid "
                          "teams: idle, non-planning, opp_a, opp_b, psp, random-plans"),
])
def test_a_misspelt_team_gets_a_suggestion(capsys, extra, message):
    assert main(["match", "--seconds", "36000", "--quiet", *extra]) == 2
    assert capsys.readouterr().err.strip() == f"psp-ros match: error: {message}"


def test_a_fixed_theta_above_max_theta_norm_is_played_and_printed_compactly(capsys):
    # max_theta_norm (config/learning.yaml, 10) caps learned updates; a fixed theta of any
    # finite norm is played, as docs/experiments.md's fixed-theta table does (norms up to 35).
    assert main(["match", "--home", "psp", "--seconds", "2", "--quiet",
                 "--theta=1e300,2,3"]) == 0
    out = capsys.readouterr().out
    assert "theta [+1.000e+300, +2.000, +3.000]; endings" in out
    assert max(len(line) for line in out.splitlines()) < 200


def test_a_theta_too_large_for_the_policy_is_refused(capsys):
    assert main(["match", "--home", "psp", "--seconds", "36000", "--quiet",
                 "--theta=1e308,1e308,0"]) == 2
    assert capsys.readouterr().err.strip() == (
        "psp-ros match: error: --theta [+1.000e+308, +1.000e+308, +0.000]: too large, "
        "theta . f would overflow (use weights far below 1e308)")


def test_the_window_lines_count_this_match_s_decisions_after_a_policy_in(capsys, tmp_path):
    policy = tmp_path / "p.yaml"
    assert main(["match", "--home", "psp", "--seconds", "300", "--quiet",
                 "--policy-out", str(policy)]) == 0
    capsys.readouterr()
    assert main(["match", "--home", "psp", "--seconds", "300", "--window", "300",
                 "--quiet", "--policy-in", str(policy)]) == 0
    out = capsys.readouterr().out
    window = re.search(r"decisions (\d+)", out)
    started = re.search(r"plans: (\d+) started", out)
    assert window and started and window.group(1) == started.group(1), out


def test_a_pool_that_never_offers_a_choice_says_why_theta_stays(capsys, tmp_path):
    """One plan in the pool: every decision is forced, so the learner's theta cannot
    move, and the match says so instead of leaving a row of zeros to puzzle over."""
    centre = (config_dir() / "plans" / "pool30" / "centre.plan").read_text()
    first = centre[: centre.index("(define", centre.index("(define") + 1)]
    (tmp_path / "one.plan").write_text(first)
    argv = ["match", "--home", "psp", "--seconds", "600", "--seed", "1", "--quiet"]
    assert main([*argv, "--pool", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "(0 chosen among several), theta [+0.000, +0.000, +0.000]" in out
    assert "plans started was the only one active: the learner never chose, so " \
           "theta could not move (it learns where plans of the pool apply together; " \
           "--plan-stats)" in out
    assert main(argv) == 0  # the default pool offers choices: no note
    assert "note:" not in capsys.readouterr().out


def test_learner_settings_with_another_number_of_features_are_refused_at_once(capsys,
                                                                              tmp_path):
    """theta must have one weight per plan feature: 4 would fail at the first decision
    (or, in a launch, in every player process); it is one line naming the file."""
    learning = tmp_path / "four.yaml"
    learning.write_text("n_features: 4\ntheta_init: [0, 0, 0, 0]\n")
    assert main(["match", "--home", "psp", "--learning", str(learning), "--seconds", "5",
                 "--quiet"]) == 2
    assert capsys.readouterr().err == (
        f"psp-ros match: error: {learning}: n_features is 4, but a plan has 3 features "
        f"(psp-features/v3: ball-path reach left, right, goalward): set n_features: 3 and "
        f"3 theta_init values\n")
    spec = tmp_path / "spec.yaml"
    spec.write_text("title: t\nopponent: opp_a\nhours: 0.01\nwindow_minutes: 0.2\n"
                    "seeds: [1]\nlearning: {n_features: 4, theta_init: [0, 0, 0, 0]}\n"
                    "methods:\n  - {name: p, team: psp, pool: plans/pool30}\n")
    assert main(["experiment", str(spec), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"psp-ros experiment: error: {spec}: learning: n_features is 4")
    assert not (tmp_path / "out").exists()  # refused before anything ran


def test_an_empty_pool_path_and_repeated_seeds_are_refused(capsys):
    with pytest.raises(SystemExit) as exc:  # Path("") would be the working directory
        main(["match", "--home", "random-plans", "--pool", "", "--seconds", "1"])
    assert exc.value.code == 2
    assert "argument --pool: expected a path, got an empty one" in capsys.readouterr().err
    assert main(["plan-values", "--seeds", "3", "1", "3"]) == 2
    assert capsys.readouterr().err == ("psp-ros plan-values: error: --seeds: 3 given twice; "
                                       "the seeds must be distinct\n")


def test_a_note_says_when_theta_cannot_move_counting_a_legacy_policy_s_steps(capsys,
                                                                            tmp_path):
    """config/learning.yaml updates theta every 3000 steps, one step a cycle: 1800
    cycles make no update; 1200 more from their policy reach step 3000, one update;
    1200 cycles from a fresh policy make none."""
    from psp_ros.learning.checkpoint import saved_steps

    policy = tmp_path / "p.yaml"
    note = "note: a match of {0} cycles is {0} learner steps, and theta is updated every " \
           "3,000 (update_every): the first update would come at step 3,000, so theta " \
           "will not move and psp plays as planning without learning\n"
    argv = ["match", "--home", "psp", "--seed", "1", "--quiet"]
    assert main([*argv, "--seconds", "180", "--policy-out", str(policy)]) == 0
    out, err = capsys.readouterr()
    assert err.count("note: ") == 1 and note.format("1,800") in err, err
    assert "theta [+0.000, +0.000, +0.000]" in out
    assert saved_steps(policy) == 1800
    assert main([*argv, "--seconds", "120", "--policy-in", str(policy)]) == 0
    out, err = capsys.readouterr()
    assert "note:" not in err + out
    assert "theta [+0.000, +0.000, +0.000]" not in out, out  # it moved, once
    assert main([*argv, "--seconds", "120"]) == 0
    out, err = capsys.readouterr()
    assert err.count("note: ") == 1 and note.format("1,200") in err, err
    # a fixed --theta is held on purpose: no note
    assert main([*argv, "--seconds", "120", "--theta=1,0,0"]) == 0
    assert "note:" not in capsys.readouterr().err


def test_a_pool_not_found_names_every_place_looked_in(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["match", "--home", "psp", "--pool", "plans/nosuch", "--seconds", "1",
                 "--quiet"]) == 2
    root = config_dir().parent
    assert capsys.readouterr().err.strip() == (
        f"psp-ros match: error: --pool: no such plan pool 'plans/nosuch'; looked in "
        f"{tmp_path}/plans/nosuch (the working directory), {root}/config/plans/nosuch "
        f"(config/), {root}/plans/nosuch (the folder of config/)")
    # from the folder of config/, that place is the working directory, said once
    monkeypatch.chdir(root)
    assert main(["match", "--home", "psp", "--pool", "plans/nosuch", "--seconds", "1",
                 "--quiet"]) == 2
    assert capsys.readouterr().err.strip().endswith(
        f"looked in {root}/plans/nosuch (the working directory), {root}/config/plans/nosuch "
        f"(config/)")
