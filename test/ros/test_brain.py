"""The player brain: its cheap decision index agrees with the full status it stands for."""

from psp_ros.experiments.match import Match
from psp_ros.ros.brain import make_player_brain
from psp_ros.sim.config import load_sim_config


def test_decision_index_is_the_status_decision_index_every_cycle():
    cfg = load_sim_config()
    match = Match("psp", "opp_a", cfg, 2)
    brain = make_player_brain("psp", cfg, 2, 7)
    changes = 0
    last = brain.decision_index()
    for _ in range(1500):
        state = match.step()
        brain.act(state)
        index = brain.decision_index()
        assert index == brain.status().decision_index
        changes += index != last
        last = index
    assert changes > 5  # decisions were taken: the index moved


def test_brains_without_a_learner_have_no_decision_index():
    cfg = load_sim_config()
    assert make_player_brain("non-planning", cfg, 1, 3).decision_index() is None
    assert make_player_brain("idle", cfg, 1, 3).decision_index() is None


def test_the_player_nodes_of_a_process_share_one_sim_config():
    # One object, so the composed players' team views are built once a cycle
    # (TeamView.build), not once per player.
    from psp_ros.ros.player_node import sim_config

    assert sim_config("") is sim_config("")
    assert sim_config("") == load_sim_config()


def test_the_status_a_player_publishes_reads_back_as_it_was():
    # PlanningStatus -> PlanStatus (the player node's message) -> PlayerStatus: nothing
    # lost, the stamp giving back the cycle.
    from types import SimpleNamespace

    from psp_ros.ros.player_node import PlayerNode
    from psp_ros.ros.status import PlayerStatus

    cfg = load_sim_config()
    match = Match("psp", "opp_a", cfg, 2)
    brain = make_player_brain("psp", cfg, 2, 7)
    for _ in range(3000):  # to a decision with a plan running
        state = match.step()
        brain.act(state)
        if brain.decision_index() and brain.status().plan_id >= 0:
            break
    status = brain.status()
    assert status.decision_index > 0 and status.plan_id >= 0
    cycle = state.cycle
    msg = PlayerNode._status_msg(SimpleNamespace(unum=7), cycle, status)
    assert PlayerStatus.from_msg(msg) == PlayerStatus.from_planning(7, cycle, status)
    assert PlayerStatus.from_msg(msg).plan_name == status.plan_name != ""
    # Who plays which role of the running plan, as uniform numbers (binding index + 1).
    run = brain.team.run
    assert status.roles == tuple(f"{role}={i + 1}" for role, i in run.binding.items())
    assert status.roles and list(msg.roles) == list(status.roles)
    assert all(1 <= int(r.split("=")[1]) <= 11 for r in status.roles)
