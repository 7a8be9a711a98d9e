"""``/psp/markers``: what the referee draws of a world state (no graph needed)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray

from psp_ros.experiments.match import Match
from psp_ros.ros.codec import sim_time
from psp_ros.ros.markers import (
    FRAME_ID,
    HEADING_LENGTH,
    LEFT,
    LEFT_KEEPER,
    NAMESPACES,
    RIGHT,
    RIGHT_KEEPER,
    MatchMarkers,
    pitch_segments,
)
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import PlayMode, WorldState

CFG = load_sim_config()


@pytest.fixture(scope="module")
def states() -> list[WorldState]:
    match = Match("non-planning", "opp_a", CFG, 3)
    return [match.step().copy() for _ in range(400)]


def by_ns(array: MarkerArray) -> dict[str, list[Marker]]:
    out: dict[str, list[Marker]] = {}
    for m in array.markers:
        out.setdefault(m.ns, []).append(m)
    return out


def xy(points) -> np.ndarray:
    return np.array([(p.x, p.y) for p in points])


def rgb(c) -> tuple[float, float, float]:
    return (round(c.r, 6), round(c.g, 6), round(c.b, 6))


def test_every_marker_is_in_the_pitch_frame_at_the_cycle_s_time(states) -> None:
    state = states[-1]
    array = MatchMarkers(CFG).of(state)
    assert set(by_ns(array)) == set(NAMESPACES)
    keys = [(m.ns, m.id) for m in array.markers]
    assert len(keys) == len(set(keys))  # a viewer replaces markers by (ns, id)
    sec, nanosec = sim_time(state.cycle)
    for m in array.markers:
        assert m.header.frame_id == FRAME_ID
        assert (m.header.stamp.sec, m.header.stamp.nanosec) == (sec, nanosec)
        assert m.action == Marker.ADD
        assert (m.lifetime.sec, m.lifetime.nanosec) == (0, 0)  # never expire
        assert m.color.a == 1.0


def test_players_ball_and_numbers_stand_where_the_state_has_them(states) -> None:
    state = states[-1]
    ns = by_ns(MatchMarkers(CFG).of(state))
    (players,) = ns["players"]
    assert players.type == Marker.SPHERE_LIST
    assert np.array_equal(xy(players.points), state.pos)
    assert {p.z for p in players.points} == {CFG.physics.player_size}
    assert players.scale.x == 2 * CFG.physics.player_size
    colours = [rgb(c) for c in players.colors]
    want = [LEFT_KEEPER, *[LEFT] * 10, RIGHT_KEEPER, *[RIGHT] * 10]
    assert colours == [tuple(round(v, 6) for v in c) for c in want]

    (headings,) = ns["headings"]
    assert headings.type == Marker.LINE_LIST
    ends = xy(headings.points)
    assert np.array_equal(ends[0::2], state.pos)
    facing = np.stack([np.cos(state.heading), np.sin(state.heading)], axis=1)
    np.testing.assert_allclose(ends[1::2] - ends[0::2], HEADING_LENGTH * facing, atol=1e-9)

    (ball,) = ns["ball"]
    assert ball.type == Marker.SPHERE
    assert (ball.pose.position.x, ball.pose.position.y) == tuple(state.ball_pos.tolist())

    numbers = ns["numbers"]
    assert [m.text for m in numbers] == [str(u) for u in range(1, 12)] * 2
    assert [m.id for m in numbers] == list(range(22))
    assert np.array_equal(xy(m.pose.position for m in numbers), state.pos)


def test_the_score_line_says_score_cycle_and_play_mode(states) -> None:
    state = dataclasses.replace(states[-1], score=(3, 1), play_mode=PlayMode.CORNER_KICK_LEFT)
    (score,) = by_ns(MatchMarkers(CFG).of(state))["score"]
    assert score.type == Marker.TEXT_VIEW_FACING
    assert score.text == f"left 3 : 1 right   cycle {state.cycle}   corner_kick_left"
    assert score.pose.position.y > CFG.pitch.half_width  # beside the pitch, not on it


def test_the_lines_are_the_pitch_s_markings_and_goals() -> None:
    pitch = CFG.pitch
    hl, hw = pitch.half_length, pitch.half_width
    segs = pitch_segments(pitch)
    ends = np.array([p for seg in segs for p in seg])
    assert np.abs(ends[:, 0]).max() == pytest.approx(hl + pitch.goal_depth)
    assert np.abs(ends[:, 1]).max() == pytest.approx(hw)
    assert {(x, y) for x in (-hl, hl) for y in (-hw, hw)} <= {tuple(p) for p in ends}
    assert ((0.0, -hw), (0.0, hw)) in segs  # the halfway line
    ring = [s for s in segs if all(math.isclose(math.hypot(*p), pitch.centre_circle_radius)
                                   for p in s)]
    assert len(ring) >= 32
    for side in (-1, 1):  # both goals: the back of the net, goal_width wide
        x = side * (hl + pitch.goal_depth)
        back = [s for s in segs if math.isclose(s[0][0], x) and math.isclose(s[1][0], x)]
        assert len(back) == 1
        assert abs(back[0][0][1] - back[0][1][1]) == pytest.approx(pitch.goal_width)
        box = [s for s in segs if math.isclose(s[0][0], side * (hl - pitch.penalty_area_length))
               and math.isclose(s[1][0], s[0][0])]
        assert len(box) == 1
        assert abs(box[0][0][1] - box[0][1][1]) == pytest.approx(pitch.penalty_area_width)
    (lines,) = by_ns(MatchMarkers(CFG).of(Match("idle", "idle", CFG, 1).state))["lines"]
    assert np.array_equal(xy(lines.points), ends)


def test_messages_are_refilled_not_left_stale(states) -> None:
    def sent(array: MarkerArray) -> MarkerArray:  # what a subscriber gets
        # (compared as messages: CDR's alignment padding is not zeroed by rclpy)
        return deserialize_message(serialize_message(array), MarkerArray)

    markers = MatchMarkers(CFG)
    first = sent(markers.of(states[10]))
    again = sent(markers.of(states[-1]))
    assert sent(markers.of(states[10])) == first  # the same state, the same picture
    assert again != first
    sec, nanosec = sim_time(states[-1].cycle)
    assert {(m.header.stamp.sec, m.header.stamp.nanosec) for m in again.markers} == {
        (sec, nanosec)}
    (players,) = by_ns(again)["players"]
    assert np.array_equal(xy(players.points), states[-1].pos)
    assert not np.array_equal(states[10].pos, states[-1].pos)
