"""The match across two hosts: two network namespaces joined by a veth pair (as root).

``psp-ros launch --nodes referee,opponent`` runs in one namespace and ``--nodes players``
(11 player processes) in the other, with the same match file, so every world state and
every command crosses a real network stack, found by multicast discovery
(``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``). The match must be the headless match of the
same seed bit for bit: the score sequence, the final state digest and every learner's
digest and theta. Then the same with 1 % and 5 % of the UDP datagrams crossing the link
dropped at random (nftables in the players' namespace): still no miss and the same
match, which holds because the lockstep topics' Fast DDS profiles repair a lost sample
within some 20 ms (config/dds/fastdds_profiles.xml).

The lockstep wait is 2.5 s, below Fast DDS's default 3 s heartbeat: without the profiles
a lost sample waits for that heartbeat, and the lossy matches would miss cycles. Where
namespaces cannot be made (not root, no ``ip`` or ``nft``) the tests skip, saying why.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from nodes_harness import LEARNING, learning_psp, write_match

from psp_ros.experiments.match import Match
from psp_ros.launch import netns
from psp_ros.ros.status import read_final_statuses
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import compared, headless_summary

CYCLES = 600
SEED = 1
LOCKSTEP_TIMEOUT_S = 2.5  # below Fast DDS's default heartbeat period (the docstring)
MATCH_TIMEOUT_S = 300.0  # start-up of 13 processes on a busy machine, and the match

pytestmark = [pytest.mark.ros, pytest.mark.system]


@pytest.fixture(scope="module")
def headless() -> Match:
    cfg = load_sim_config()
    match = Match(learning_psp(cfg), "opp_a", cfg, SEED)
    match.run(CYCLES)
    return match


@pytest.mark.parametrize("loss_permille", [0, 10, 50], ids=["no_loss", "loss_1pc", "loss_5pc"])
def test_match_across_two_namespaces_equals_headless(
        loss_permille: int, headless: Match, ros_env: dict[str, str], tmp_path: Path) -> None:
    reason = netns.unavailable_reason(loss=loss_permille > 0)
    if reason is not None:
        pytest.skip(reason)
    match_file = write_match(tmp_path / "match.yaml", home="psp", away="opp_a", seed=SEED,
                             max_cycles=CYCLES, lockstep_timeout=LOCKSTEP_TIMEOUT_S,
                             learning=LEARNING)
    with netns.netns_pair() as pair:
        pair.set_loss(loss_permille)
        run = netns.play_split(pair, match_file, tmp_path, ros_env, MATCH_TIMEOUT_S)
        names = {pair.a, pair.b}
    assert not names & set(netns.namespaces()), "the namespaces were not removed"

    assert not run.timed_out, f"waiting for both launchers to end: {run.timed_out}\n" \
                              f"{run.logs()}"
    assert run.referee_code == 0 and run.players_code == 0, run.logs()
    assert run.link.get("rx_packets", 0) > CYCLES * 11, f"the link carried little: {run.link}"
    if loss_permille:
        assert run.dropped > 0, "the loss rules dropped nothing: no loss was injected"

    summary: dict[str, Any] = run.summary or {}
    assert summary.get("time_over") is True, run.logs()
    assert summary["misses"]["total"] == 0, (summary["misses"], run.dropped)
    assert compared(summary) == compared(headless_summary(headless))
    assert summary["goals"], "a match with no goal proves little: pick another seed"

    learner = headless.home.chooser
    theta_hex = [float(w).hex() for w in learner.theta]
    assert any(float(w) != 0.0 for w in learner.theta), "theta never moved: a weak check"
    finals = read_final_statuses(run.players_dir)
    assert sorted(finals) == list(range(1, 12))
    for unum, final in finals.items():
        assert final.time_over is True and final.cycle == CYCLES, unum
        assert final.decision_index == learner.decisions, unum
        assert [w.hex() for w in final.theta] == theta_hex, unum
        assert final.digest == learner.state_digest(), unum
    line = run.players_line or {}
    assert line.get("agree") is True and line.get("time_over") is True, line
    assert line["learner"] == {"decision_index": learner.decisions,
                               "digest": learner.state_digest(), "theta_hex": theta_hex}
