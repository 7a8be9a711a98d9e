"""The one summary record of a match: its text stays a few lines, its --json line stays
small however long the match, and the headless command prints the record a test builds."""

import json

from psp_ros.cli.main import main
from psp_ros.experiments.match import Match
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.summary import (
    GOALS_SHOWN,
    headless_summary,
    summary_brief,
    summary_line,
    summary_text,
)


def _long_match_record() -> dict:
    # What a 2-hour launched match ends with: hundreds of goals, gaps of the opponent.
    goals = [[100 + 150 * k, "left" if k % 5 else "right"] for k in range(480)]
    return {"event": "match_summary", "mode": "lockstep", "seed": 3, "time_over": True,
            "cycles": 72_000, "score": [384, 96], "goals": goals,
            "command_stats": {"rejected": 0, "clamped": 2, "kicks_out_of_reach": 1},
            "restarts": {"kick_ins": 5, "corner_kicks": 1, "goal_kicks": 7, "drop_balls": 0},
            "state_digest": "ab" * 32, "ball": ["0x0.0p+0", "0x0.0p+0"],
            "misses": {"total": 3, "cycles": 2, "left": {str(u): 0 for u in range(1, 12)},
                       "right": 3, "right_gaps": [[10 * k, 10 * k] for k in range(300)]},
            "dropped": {"stale_cycle": 4, "duplicate": 0}, "repeats": 12,
            "wall_seconds": 160.0, "cycles_per_second": 450.0}


def test_the_text_of_a_long_match_stays_a_few_short_lines():
    text = summary_text(_long_match_record(), "psp", "opp_a")
    lines = text.splitlines()
    assert lines[0] == "psp 384 - 96 opp_a   (7200 s simulated, seed 3, lockstep)"
    assert lines[1] == "goals per 100 s: psp 5.33, opp_a 1.33"
    assert f"... {480 - GOALS_SHOWN} more (summary.json) ..." in lines[2]
    assert "lockstep: misses 3 in 2 cycles; dropped messages: stale cycle 4;" in text
    assert "state digest: abababababababab " in text
    assert len(lines) <= 9 and max(len(line) for line in lines) < 200


def test_the_json_line_drops_what_grows_with_the_match_and_keeps_the_rest():
    record = _long_match_record()
    brief = summary_brief(record)
    assert "goals" not in brief and brief["goal_count"] == 480
    assert brief["misses"]["right_gaps"] == 300 and brief["misses"]["total"] == 3
    assert brief["state_digest"] == record["state_digest"]
    assert {k: v for k, v in brief.items() if k not in ("goal_count", "misses")} == \
        {k: v for k, v in record.items() if k not in ("goals", "misses")}
    assert len(summary_line(record)) < 1200 < len(json.dumps(record))
    assert record["goals"] and len(record["misses"]["right_gaps"]) == 300  # not modified


def test_a_stopped_node_match_says_so_and_a_headless_one_does_not():
    record = {**_long_match_record(), "time_over": False}
    assert summary_text(record).splitlines()[0].endswith("lockstep, stopped early)")
    headless = {**record, "mode": "headless"}
    assert summary_text(headless).splitlines()[0].endswith("headless)")
    assert "lockstep:" not in summary_text({k: v for k, v in headless.items()
                                            if k not in ("misses", "dropped", "repeats")})


def test_psp_ros_match_json_is_the_record_of_the_same_match(capsys, tmp_path):
    full = tmp_path / "summary.json"
    assert main(["match", "--home", "psp", "--seconds", "40", "--seed", "4", "--quiet",
                 "--json", "--summary-out", str(full)]) == 0
    out = capsys.readouterr().out.splitlines()
    line = json.loads(out[-1])
    match = Match("psp", "opp_a", load_sim_config(), 4)
    match.run(400)
    expected = headless_summary(match)
    record = json.loads(full.read_text())
    for key in ("cycles", "score", "goals", "command_stats", "restarts", "state_digest",
                "ball", "mode", "seed"):
        assert record[key] == expected[key], key
    assert line == summary_brief(record)
    assert line["learner"]["digest"] == match.home.chooser.state_digest()
    assert line["learner"]["decision_index"] == match.home.chooser.decisions
    assert f"state digest: {expected['state_digest'][:16]} " in "\n".join(out)
