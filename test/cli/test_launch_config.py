"""The launcher without processes: bad launch configs are refused before any node starts
(exit 2, one line naming the key), where pools are found, the nodes' scheduling, and how
the final agreement of the learners is judged."""

import io
from pathlib import Path

import pytest
import yaml

from psp_ros.cli.main import main
from psp_ros.config import config_dir


@pytest.mark.parametrize(("values", "needle"), [
    ({"home": "brazil"}, "home: unknown team 'brazil'"),
    ({"max_cycles": -1}, "max_cycles must be in 0..1000000000 (0: no limit), got -1"),
    ({"max_cycles": 2_000_000_000}, "max_cycles must be in 0..1000000000"),  # the referee's
    ({"players": []}, "players must list at least one uniform number (1..11)"),
    ({"respawn": -1}, "respawn must be >= 0 (0: never), got -1"),
    ({"players_per_process": 4}, "players_per_process must be 1 or 11"),
    ({"lockstep_timeout": 0}, "lockstep_timeout must be in [0.001, 600] s, got 0"),
    ({"mode": "fast"}, "mode must be lockstep or realtime, got 'fast'"),
    ({"ros_domain_id": 300}, "ros_domain_id must be in 0..232"),
    ({"home": "non-planning", "policy_in": "p.yaml"}, "policy_in and reset_trace apply to "
                                                     "a psp home team"),
    ({"home": "psp", "reset_trace": True}, "reset_trace needs a policy_in"),
    ({"home": "psp", "policy_in": "no/such/policy.yaml"}, "policy_in: no such file"),
    ({"home": "psp", "pool": "no/such/pool"}, "pool: no such plan pool 'no/such/pool'; "
     f"looked in {Path.cwd() / 'no/such/pool'} (the working directory), "
     f"{config_dir() / 'no/such/pool'} (config/)"),
    ({"home": "psp", "learning": {"step_size": -1}}, "step_size"),
    ({"speed": 3}, "speed"),
    ({"node_scheduling": "fifo"}, "node_scheduling must be batch or normal, got 'fifo'"),
    ({"namespace": "/2nd"}, "namespace: '/2nd' is not a ROS namespace: use /NAME"),
    ({"namespace": "/a b"}, "namespace: '/a b' is not a ROS namespace"),
])
def test_bad_launch_config_is_one_clear_line(tmp_path, capsys, values, needle):
    cfg = tmp_path / "match.yaml"
    cfg.write_text(yaml.safe_dump(values))
    assert main(["launch", str(cfg), "--run-dir", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run" / "children.json").exists()  # nothing was started
    assert f"{cfg}: " in err  # the file is named


def test_a_bad_option_is_not_blamed_on_the_file(tmp_path, capsys):
    cfg = tmp_path / "match.yaml"
    cfg.write_text(yaml.safe_dump({"max_cycles": 3600}))
    assert main(["launch", str(cfg), "--max-cycles", "-5", "--quiet"]) == 2
    assert capsys.readouterr().err == (
        f"psp-ros launch: error: {cfg} with --max-cycles -5: max_cycles must be in "
        f"0..1000000000 (0: no limit), got -5\n")
    cfg.write_text(yaml.safe_dump({"max_cycles": -5}))  # the file's own mistake
    assert main(["launch", str(cfg), "--seed", "3", "--quiet"]) == 2
    assert capsys.readouterr().err == (f"psp-ros launch: error: {cfg}: max_cycles must be "
                                       f"in 0..1000000000 (0: no limit), got -5\n")


@pytest.mark.parametrize("policy", ["batch", "normal"])
def test_only_the_nodes_the_referee_wakes_get_the_batch_policy(tmp_path, monkeypatch, policy):
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.supervisor import Launcher
    from psp_ros.ros.scheduling import SCHED_ENV

    monkeypatch.setenv(SCHED_ENV, "batch")  # inherited from the shell: not for the referee
    launcher = Launcher(load_match_config(None, node_scheduling=policy), tmp_path,
                        status_stream=None)
    assert SCHED_ENV not in launcher.env_for("referee")
    for name in ("player_3", "players", "opponent", "opponent_2"):
        assert launcher.env_for(name).get(SCHED_ENV) == ("batch" if policy == "batch" else None)


def test_a_plan_pool_that_does_not_parse_is_refused_before_any_node_starts(tmp_path, capsys):
    pool = tmp_path / "pool"
    pool.mkdir()
    (pool / "broken.plan").write_text("(define (plan broken)\n  (:roles a b\n")
    cfg = tmp_path / "match.yaml"
    cfg.write_text(yaml.safe_dump({"home": "psp", "pool": str(pool)}))
    assert main(["launch", str(cfg), "--run-dir", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"home team 'psp': {pool / 'broken.plan'}:3:1: expected ')'" in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run" / "children.json").exists()


@pytest.mark.parametrize("home", ["non-planning", "psp"])
def test_a_sim_config_with_a_bad_key_is_refused_before_any_node_starts(tmp_path, capsys,
                                                                       home):
    sim = tmp_path / "sim.yaml"
    sim.write_text("foo: 1\n")
    cfg = tmp_path / "match.yaml"
    cfg.write_text(yaml.safe_dump({"home": home, "sim_config": str(sim)}))
    assert main(["launch", str(cfg), "--run-dir", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "sim_config:" in err and "unknown key 'foo'" in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run" / "children.json").exists()


def test_a_node_that_refused_its_config_is_not_started_again(tmp_path):
    import subprocess
    import sys

    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.processes import Child, last_words
    from psp_ros.launch.supervisor import Launcher

    launcher = Launcher(load_match_config(None, respawn=2), tmp_path, status_stream=None)
    log = tmp_path / "player_3.log"
    log.write_text("starting\nplayer: error: unum must be in 1..11, got 99\n\n")
    assert last_words(log) == ": player: error: unum must be in 1..11, got 99"
    assert last_words(tmp_path / "no_such.log") == ""
    for code, again in ((2, False), (1, True)):
        proc = subprocess.Popen([sys.executable, "-c", f"raise SystemExit({code})"])
        proc.wait()
        child = Child("player_3", proc, log, [sys.executable, "-c", "pass"])
        assert launcher.respawn(child) is again
        if again:
            child.proc.wait()


def test_a_node_that_refused_its_config_stops_the_match(tmp_path):
    # Not started again, it would leave the match playing on with no-ops, one lockstep
    # timeout a cycle: the launcher's supervision stops it, exit 2.
    import signal
    import subprocess
    import sys
    from types import SimpleNamespace

    from rclpy.task import Future

    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.monitor import Monitor
    from psp_ros.launch.processes import Child, exit_text
    from psp_ros.launch.supervisor import Launcher

    out = io.StringIO()
    launcher = Launcher(load_match_config(None), tmp_path, out=out, status_stream=None)
    log = tmp_path / "player_3.log"
    log.write_text("psp-ros-player: error: parameter policy_in: no such file 'p.yaml'\n")
    proc = subprocess.Popen([sys.executable, "-c", "raise SystemExit(2)"])
    proc.wait()
    launcher.children["player_3"] = Child("player_3", proc, log, [sys.executable])
    monitor = SimpleNamespace(launcher=launcher, done=Future(), code=0)
    Monitor._tick(monitor)
    assert monitor.done.done() and monitor.code == 2
    assert out.getvalue() == (
        f"error: player_3 refused its configuration: psp-ros-player: error: parameter "
        f"policy_in: no such file 'p.yaml'; stopping the match (see {log})\n")
    # A process killed by a signal is named by it, not by its log's last line.
    assert exit_text(-signal.SIGKILL, log) == "was killed by SIGKILL"
    assert exit_text(1, log).startswith("exited with code 1: psp-ros-player: error:")


@pytest.mark.parametrize("mark", ["children.json", "summary.json", "policy_player_4.yaml",
                                  "bag"])
def test_a_run_folder_of_an_earlier_run_is_refused(tmp_path, capsys, mark):
    # A launch would write over its summary and bag and delete its learned policies
    # (perhaps the very policy_in it was given): refused before anything starts.
    run = tmp_path / "run"
    run.mkdir()
    (run / mark).write_text("{}")
    (run / "kept.txt").write_text("mine")
    assert main(["launch", "--run-dir", str(run), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"psp-ros launch: error: --run-dir {run}: holds an earlier run "
                   f"({mark.replace('4', '*')}), which this launch would write over: give a "
                   f"new folder (or none, for runs/<timestamp>/), or delete that one")
    assert sorted(p.name for p in run.iterdir()) == sorted([mark, "kept.txt"])
    (run / mark).unlink()
    (run / "file").write_text("")
    assert main(["launch", "--run-dir", str(run / "file"), "--quiet"]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err


def test_the_status_line_names_the_opponent_and_its_rate_since_a_swap(tmp_path):
    from types import SimpleNamespace

    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.monitor import Monitor
    from psp_ros.launch.supervisor import Launcher
    from psp_ros.ros.status import PlayerStatus, StatusBoard

    launcher = Launcher(load_match_config(None, home="psp", players=[1]), tmp_path,
                        status_stream=None)
    board = StatusBoard([1])
    board.add(PlayerStatus(unum=1, decision_index=40, plan_id=2, plan_name="p", stage=0,
                           theta=(1.0, -2.0, 0.5), digest="ab", cycle=1990))
    diag = {"cycle": "2000", "score_left": "4", "score_right": "1", "play_mode": "play_on",
            "misses_total": "0", "cycles_per_second": "500.0"}
    monitor = SimpleNamespace(_diag=diag, launcher=launcher, board=board, _since_swap=None)
    line = Monitor.status_line(monitor)
    assert "score 4-1 v opp_a  goals/100s 2.00-0.50  theta@40 [" in line, line
    # After a swap at cycle 1000 with the score 3-1: the new opponent, and the rate
    # against it alone.
    launcher.swaps.append((1000, "opp_b"))
    monitor._since_swap = (1000, 3, 1)
    line = Monitor.status_line(monitor)
    assert "score 4-1 v opp_b  goals/100s since the swap 1.00-0.00" in line, line


def test_a_pool_is_found_from_the_working_directory_or_under_config(tmp_path, monkeypatch):
    from psp_ros.args import user_path
    from psp_ros.config import config_dir
    from psp_ros.launch.config import load_match_config

    monkeypatch.chdir(tmp_path)
    assert user_path("plans/pool30") == config_dir() / "plans" / "pool30"
    assert user_path("config/plans/pool30") == config_dir() / "plans" / "pool30"
    (tmp_path / "plans" / "pool30").mkdir(parents=True)  # one of the user's own wins
    assert user_path("plans/pool30").resolve() == (tmp_path / "plans" / "pool30").resolve()
    assert user_path("no/such").as_posix() == "no/such"  # as given, for the error
    cfg = load_match_config(None, home="psp", pool="plans/pool45")
    assert cfg.pool == str(config_dir() / "plans" / "pool45")


def test_launch_home_overrides_the_match_file(tmp_path, monkeypatch):
    import argparse

    from psp_ros.cli import launch

    seen = {}

    class Stop(Exception):
        pass

    def fake_check(cfg):
        seen["home"] = cfg.home
        raise Stop

    parser = argparse.ArgumentParser()
    launch.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["launch", "--home", "psp", "--run-dir", str(tmp_path)])
    monkeypatch.setattr(launch, "check_config", fake_check)
    with pytest.raises(Stop):
        launch.run_launch(args)
    assert seen["home"] == "psp"


def _status(unum, decision, digest, cycle=100, time_over=None):
    from psp_ros.ros.status import PlayerStatus

    return PlayerStatus(unum=unum, decision_index=decision, plan_id=3, plan_name="centre",
                        stage=1, theta=(0.5, -0.25, 0.0), digest=digest, cycle=cycle,
                        time_over=time_over)


def test_an_interrupted_match_is_judged_at_the_last_decision_all_reported(tmp_path):
    """Ctrl-C stops the players a cycle apart; their final digests differ because the
    learner moves every cycle. What they published at a common decision must agree."""
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.report import final_agreement
    from psp_ros.launch.supervisor import Launcher
    from psp_ros.ros.status import StatusBoard, write_final_status

    out = io.StringIO()
    launcher = Launcher(load_match_config(None, home="psp"), tmp_path, out=out,
                        status_stream=None)
    board = StatusBoard(range(1, 12))
    for u in range(1, 12):
        board.add(_status(u, 7, "aaaa"))
        if u != 4:  # player 4 was stopped before its 8th decision
            board.add(_status(u, 8, "bbbb"))
        cycle = 1208 if u % 2 else 1207
        write_final_status(tmp_path, _status(u, 8, f"final{cycle}", cycle, time_over=False))
    launcher._board = board
    agreement = final_agreement(launcher)
    assert agreement.agree and agreement.decision_index == 7 and agreement.digest == "aaaa"
    assert "the players at cycles 1207-1208" in out.getvalue()

    # Finals of one cycle (TIME_OVER, or every player stopped at once) are compared as
    # they are: a digest that differs there is a real disagreement.
    for u in range(1, 12):
        write_final_status(tmp_path, _status(u, 9, "odd" if u == 5 else "cccc", 1300,
                                             time_over=True))
    agreement = final_agreement(launcher)
    assert not agreement.agree and agreement.differ == (5,)


@pytest.mark.parametrize(("home", "theta_line"), [
    ("psp", "theta at the end (cycle 3600): [+0.500000, -0.250000, +0.000000]"),
    ("random-plans", None),  # it reports its decisions, but has no theta to show
])
def test_the_final_report_says_when_theta_is_and_only_for_a_learner(tmp_path, home,
                                                                   theta_line):
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.report import final_agreement, report_learners
    from psp_ros.launch.supervisor import Launcher
    from psp_ros.ros.status import write_final_status

    out = io.StringIO()
    launcher = Launcher(load_match_config(None, home=home), tmp_path, out=out,
                        status_stream=None)
    for u in range(1, 12):
        write_final_status(tmp_path, _status(u, 72, "abcd", 3600, time_over=True))
    assert report_learners(launcher, {"time_over": True}, final_agreement(launcher))
    lines = out.getvalue().splitlines()
    assert lines[-1] == "11/11 players agree at decision 72: digest abcd"
    assert lines[:-1] == ([theta_line] if theta_line else [])


def test_a_long_matchs_goals_line_names_the_first_and_last_goals():
    from psp_ros.sim.summary import goals_text

    assert goals_text([]) == "goals: none"
    assert goals_text([[354, "left"], [569, "right"]]) == "goals: 354 left, 569 right (2)"
    many = [[100 * k, "left"] for k in range(1, 31)]
    assert goals_text(many) == (
        "goals: 100 left, 200 left, 300 left, 400 left, 500 left, 600 left, ... 18 more "
        "(summary.json) ..., 2500 left, 2600 left, 2700 left, 2800 left, 2900 left, "
        "3000 left (30)")


@pytest.mark.parametrize("key", ["seed", "max_cycles", "lockstep_timeout", "startup_timeout",
                                 "cycle_period"])
def test_the_launcher_takes_the_referees_range_and_default(key):
    # One source: the match file refuses what the referee node would, and no more.
    import re

    from psp_ros.config import ConfigError
    from psp_ros.launch.config import MatchLaunchConfig, load_match_config
    from psp_ros.ros.node_params import RefereeParams

    spec = RefereeParams.spec(key)
    lo, hi = spec.range
    for value in (lo, hi):
        assert getattr(load_match_config(None, **{key: value}), key) == value
    step = 1 if isinstance(spec.default, int) else 0.0005
    for value in (lo - step, hi + step):
        with pytest.raises(ConfigError, match=re.escape(f"{key} must be in {spec.limits_text()}")):
            load_match_config(None, **{key: value})
    if key != "max_cycles":  # the launcher plays 3000 cycles, the referee has no limit
        assert getattr(MatchLaunchConfig(), key) == spec.default


@pytest.mark.parametrize(("nodes", "started"), [
    ("referee,opponent", ["referee", "opponent"]),
    ("players", [f"player_{u}" for u in range(1, 12)]),
    ("opponent", ["opponent"]),
])
def test_nodes_starts_only_the_parts_asked_for(tmp_path, monkeypatch, nodes, started):
    from psp_ros.cli.launch import node_parts
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.supervisor import Launcher

    spawned: list[str] = []
    launcher = Launcher(load_match_config(None, nodes=node_parts(nodes)), tmp_path,
                        status_stream=None)
    monkeypatch.setattr(launcher, "spawn", lambda name, *a, **k: spawned.append(name))
    launcher.start()
    assert spawned == started


@pytest.mark.parametrize(("option", "needle"), [
    ("referee,coach", "--nodes: expected some of referee, players, opponent"),
    (",", "--nodes: expected some of referee, players, opponent"),
])
def test_bad_nodes_option_is_one_line(capsys, option, needle):
    with pytest.raises(SystemExit) as exc:
        main(["launch", "--nodes", option, "--quiet"])
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err


def test_a_recording_needs_the_referee_here(tmp_path, capsys):
    cfg = tmp_path / "match.yaml"
    cfg.write_text(yaml.safe_dump({"record": True, "nodes": ["players"]}))
    assert main(["launch", str(cfg), "--quiet"]) == 2
    assert "record needs the referee among the nodes" in capsys.readouterr().err


def test_the_silent_nodes_of_the_referees_diagnostics_are_read_back():
    from psp_ros.launch.monitor import parse_silent
    from psp_ros.ros.referee_node import silent_text

    silent = {"player_3": 12.5, "opponent": 6.0}
    assert parse_silent(silent_text(silent)) == silent
    assert parse_silent("") == {} and parse_silent("player_3 soon") == {}


def test_a_node_is_found_by_the_process_that_hosts_it(tmp_path):
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.supervisor import Launcher

    launcher = Launcher(load_match_config(None, players_per_process=11), tmp_path,
                        status_stream=None)
    launcher.children = {"players": "P", "opponent": "O1", "opponent_2": "O2"}
    assert launcher.child_of_node("player_7") == "P"
    assert launcher.child_of_node("opponent") == "O2"  # the one swapped in last
    assert launcher.child_of_node("referee") is None


def test_a_split_match_whose_other_host_is_missing_stops_with_a_clear_error(tmp_path):
    import io

    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.monitor import REFEREE_HEARD_S, Monitor
    from psp_ros.launch.supervisor import Launcher

    def monitor(nodes: tuple[str, ...]) -> Monitor:
        m = object.__new__(Monitor)  # its checks only, without a ROS node
        m.launcher = Launcher(load_match_config(None, nodes=nodes), tmp_path / "_".join(nodes),
                              out=io.StringIO(), status_stream=None)
        m._diag, m._diag_at, m._started = {}, None, 1000.0
        return m

    players = monitor(("players",))  # the referee's host never heard
    startup = players.launcher.cfg.startup_timeout
    assert not players._other_host_missing(1000.0 + startup + REFEREE_HEARD_S - 1)
    assert players._other_host_missing(1000.0 + startup + REFEREE_HEARD_S)
    assert "error: the referee was never heard for " in players.launcher.out.getvalue()
    players._diag_at = 2000.0  # heard, then gone
    assert not players._other_host_missing(2000.0 + REFEREE_HEARD_S - 1)
    assert players._other_host_missing(2000.0 + REFEREE_HEARD_S)
    assert "the referee has been silent for 30 s" in players.launcher.out.getvalue()

    referee = monitor(("referee", "opponent"))
    referee._diag = {"cycle": "0", "absent": ""}
    assert not referee._other_host_missing(5000.0)
    referee._diag = {"cycle": "12", "absent": ", ".join(f"player_{u}" for u in range(1, 12))}
    assert referee._other_host_missing(5000.0)
    out = referee.launcher.out.getvalue()
    assert "error: no player answered by the kick-off: is the host with --nodes players" in out
    referee._diag = {"cycle": "12", "absent": "player_3"}  # one crashed: not this error
    assert not referee._other_host_missing(5000.0)


def test_a_namespace_is_written_as_ros_writes_it_and_an_option_overrides_it(tmp_path):
    from psp_ros.launch.config import load_match_config

    cfg = tmp_path / "match.yaml"
    cfg.write_text("namespace: m2/\n")
    assert load_match_config(cfg).namespace == "/m2"
    assert load_match_config(cfg, namespace="/lab/m3").namespace == "/lab/m3"
    assert load_match_config(None).namespace == "/psp"


def test_launch_namespace_option_refuses_a_bad_name_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["launch", "--namespace", "/9", "--run-dir", str(tmp_path / "run")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "'/9' is not a ROS namespace" in err and "Traceback" not in err


def test_the_launcher_notes_when_the_players_cannot_update_theta(tmp_path):
    """By hand, config/learning.yaml's update_every 3000 and one learner step a cycle:
    1500 cycles make no update; from a policy of 1800 steps 1200 cycles reach step
    3000; other learner settings, or a team that does not learn, no note."""
    from psp_ros.cli.main import main
    from psp_ros.launch.config import load_match_config
    from psp_ros.launch.supervisor import Launcher

    def note(**cfg):
        return Launcher(load_match_config(None, **cfg), tmp_path / "run",
                        status_stream=None).theta_note()

    assert note(home="psp", max_cycles=1500) == (
        "a match of 1,500 cycles is 1,500 learner steps, and theta is updated every 3,000 "
        "(update_every): the first update would come at step 3,000, so theta will not move "
        "and psp plays as planning without learning")
    assert note(home="psp", max_cycles=3000) is None
    assert note(home="psp", max_cycles=1500, learning={"update_every": 300}) is None
    assert note(home="psp", max_cycles=0) is None  # no end: it updates in time
    assert note(home="non-planning", max_cycles=1500) is None
    assert note(home="psp", max_cycles=1500, nodes=["referee", "opponent"]) is None
    policy = tmp_path / "p.yaml"
    assert main(["match", "--home", "psp", "--seconds", "180", "--quiet",
                 "--policy-out", str(policy)]) == 0
    assert note(home="psp", max_cycles=1200, policy_in=str(policy)) is None
    assert "after the legacy policy's 1,800" in note(home="psp", max_cycles=1199,
                                                      policy_in=str(policy))
