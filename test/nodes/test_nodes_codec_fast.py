"""The serialized-WorldState fast path decodes exactly what rclpy's deserializer does."""

from __future__ import annotations

import math

import numpy as np
import pytest
from psp_ros_msgs.msg import WorldState
from rclpy.serialization import deserialize_message, serialize_message

from psp_ros.experiments.match import Match
from psp_ros.ros.codec import world_state_from_msg, world_state_from_serialized, world_state_to_msg
from psp_ros.sim.config import load_sim_config
from psp_ros.sim.state import WorldState as DomainState


def same(a: DomainState, b: DomainState) -> None:
    for name in ("cycle", "play_mode", "score", "ball_owner", "mode_cycle"):
        assert getattr(a, name) == getattr(b, name), name
    assert np.float64(a.reward).tobytes() == np.float64(b.reward).tobytes()
    for name in ("ball_pos", "ball_vel", "pos", "vel", "heading"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


@pytest.mark.parametrize("frame_id_length", range(0, 17))
def test_fast_decode_matches_rclpy(frame_id_length: int) -> None:
    match = Match("non-planning", "opp_a", load_sim_config(), 3)
    for _ in range(60 + frame_id_length):
        state = match.step()
    msg = world_state_to_msg(state)
    msg.header.frame_id = "f" * frame_id_length
    if frame_id_length % 3 == 0:  # non-finite values travel unchanged (receivers validate)
        msg.players[21].heading = math.nan
        msg.ball.vx = -math.inf
        msg.reward = -0.0
        msg.ball_owner = -1
        msg.cycle = 2**32 - 1
    data = serialize_message(msg)
    same(world_state_from_serialized(data),
         world_state_from_msg(deserialize_message(data, WorldState)))


def test_fast_decode_refuses_bad_play_mode_and_short_data() -> None:
    msg = WorldState()
    msg.play_mode = 200
    with pytest.raises(ValueError):
        world_state_from_serialized(serialize_message(msg))
    with pytest.raises(ValueError):
        world_state_from_serialized(serialize_message(WorldState())[:600])
