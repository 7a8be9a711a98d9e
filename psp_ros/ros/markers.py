"""``/psp/markers``: the match as a visualization_msgs/MarkerArray, for RViz or Foxglove.

The referee publishes it on a wall-clock timer (``markers_period``, ten a second by
default), and only while something subscribes, so a match nobody watches pays a
subscriber count per tick. It is a view, not a record: the lockstep runs at hundreds
of cycles a second, a viewer needs about ten frames. ``/psp/world_state`` has every
cycle.

Everything is in one frame, ``pitch``: the world state's own (metres; x from the left
team's goal toward the right team's, y toward the left touch line as seen from the
left team's goal, z up, the centre spot at the origin). Every message carries the
whole picture (grass, lines, goals, players, headings, ball, numbers, score), so a
viewer that joins late draws it at once; markers are ADDed by (ns, id) and never
expire.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from psp_ros.ros.codec import sim_time
from psp_ros.sim.config import SimConfig
from psp_ros.sim.geometry import Pitch
from psp_ros.sim.state import N_PER_TEAM, N_PLAYERS, WorldState

FRAME_ID = "pitch"
# matplotlib's tab:blue and tab:red, the colours of the left and right teams in the
# launcher's goal-rate plot; the keepers a lighter shade of their team's.
LEFT = (0.12, 0.47, 0.71)
RIGHT = (0.84, 0.15, 0.16)
LEFT_KEEPER = (0.55, 0.75, 0.90)
RIGHT_KEEPER = (0.96, 0.60, 0.60)
WHITE = (1.0, 1.0, 1.0)
GRASS = (0.16, 0.45, 0.20)
BALL = (1.0, 0.65, 0.0)
DARK = (0.1, 0.1, 0.1)
LINE_WIDTH = 0.15  # m
HEADING_LENGTH = 1.2  # m: the line from a player's centre along the way it faces
BALL_DIAMETER = 0.5  # m, drawn larger than the 0.17 m ball: that is a dot on 105 m
CIRCLE_SEGMENTS = 36
MARGIN = 5.0  # m of grass around the lines
NAMESPACES = ("grass", "lines", "players", "headings", "ball", "numbers", "score")


def _colour(rgb: tuple[float, float, float], alpha: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def _point(x: float, y: float, z: float = 0.0) -> Point:
    return Point(x=float(x), y=float(y), z=float(z))


def pitch_segments(pitch: Pitch) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The pitch markings and goals as line segments ((x0, y0), (x1, y1)), in metres:
    outline, halfway line, centre circle, both penalty and goal areas, both goals."""
    hl, hw = pitch.half_length, pitch.half_width
    segs = [((-hl, -hw), (hl, -hw)), ((hl, -hw), (hl, hw)), ((hl, hw), (-hl, hw)),
            ((-hl, hw), (-hl, -hw)), ((0.0, -hw), (0.0, hw))]
    r = pitch.centre_circle_radius
    ring = [(r * math.cos(2 * math.pi * k / CIRCLE_SEGMENTS),
             r * math.sin(2 * math.pi * k / CIRCLE_SEGMENTS)) for k in range(CIRCLE_SEGMENTS)]
    segs += [(ring[k], ring[(k + 1) % CIRCLE_SEGMENTS]) for k in range(CIRCLE_SEGMENTS)]
    for side in (-1.0, 1.0):  # -1: the left team's end, +1: the right team's
        line = side * hl
        for depth, half in ((pitch.penalty_area_length, pitch.penalty_area_width / 2),
                            (pitch.goal_area_length, pitch.goal_area_width / 2),
                            (-pitch.goal_depth, pitch.goal_width / 2)):  # the goal, behind
            inner = line - side * depth
            segs += [((line, -half), (inner, -half)), ((inner, -half), (inner, half)),
                     ((inner, half), (line, half))]
    return segs


class MatchMarkers:
    """The MarkerArray of a world state. Built once per config; each call refills the
    positions, stamps and texts of the same messages (the referee publishes them at
    once, so nothing else holds them meanwhile)."""

    def __init__(self, cfg: SimConfig) -> None:
        pitch = cfg.pitch
        self._player_z = cfg.physics.player_size
        grass = self._marker("grass", Marker.CUBE, GRASS)
        grass.pose.position.z = -0.06
        grass.scale.x = pitch.length + 2 * (MARGIN + pitch.goal_depth)
        grass.scale.y = pitch.width + 2 * MARGIN
        grass.scale.z = 0.1
        lines = self._marker("lines", Marker.LINE_LIST, WHITE)
        lines.scale.x = LINE_WIDTH
        lines.points = [_point(x, y) for seg in pitch_segments(pitch) for x, y in seg]
        players = self._marker("players", Marker.SPHERE_LIST, WHITE)
        d = 2 * cfg.physics.player_size
        players.scale.x = players.scale.y = players.scale.z = d
        players.colors = [_colour(self.team_colour(i)) for i in range(N_PLAYERS)]
        headings = self._marker("headings", Marker.LINE_LIST, DARK)
        headings.scale.x = LINE_WIDTH
        ball = self._marker("ball", Marker.SPHERE, BALL)
        ball.scale.x = ball.scale.y = ball.scale.z = BALL_DIAMETER
        numbers = []
        for i in range(N_PLAYERS):
            m = self._marker("numbers", Marker.TEXT_VIEW_FACING, WHITE, marker_id=i)
            m.scale.z = 1.2
            m.text = str(i % N_PER_TEAM + 1)
            numbers.append(m)
        score = self._marker("score", Marker.TEXT_VIEW_FACING, WHITE)
        score.scale.z = 3.0
        score.pose.position.y = pitch.half_width + MARGIN / 2
        self._players, self._headings, self._ball = players, headings, ball
        self._numbers, self._score = numbers, score
        self._array = MarkerArray(markers=[grass, lines, players, headings, ball, *numbers,
                                           score])

    @staticmethod
    def team_colour(i: int) -> tuple[float, float, float]:
        """The colour of player index ``i`` (0..10 left, 11..21 right; 0 and 11 keep goal)."""
        if i < N_PER_TEAM:
            return LEFT_KEEPER if i == 0 else LEFT
        return RIGHT_KEEPER if i == N_PER_TEAM else RIGHT

    @staticmethod
    def _marker(ns: str, kind: int, rgb: tuple[float, float, float],
                marker_id: int = 0) -> Marker:
        m = Marker(ns=ns, id=marker_id, type=kind, action=Marker.ADD,
                   lifetime=Duration(sec=0, nanosec=0), frame_locked=False)
        m.header.frame_id = FRAME_ID
        m.pose.orientation.w = 1.0
        m.color = _colour(rgb)
        return m

    def of(self, state: WorldState) -> MarkerArray:
        """Every marker of ``state``, stamped with its simulated time."""
        sec, nanosec = sim_time(state.cycle)
        for m in self._array.markers:
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
        z = self._player_z
        pos = state.pos.tolist()
        self._players.points = [_point(x, y, z) for x, y in pos]
        tips = []
        for (x, y), h in zip(pos, state.heading.tolist(), strict=True):
            tips += [_point(x, y, z), _point(x + HEADING_LENGTH * math.cos(h),
                                             y + HEADING_LENGTH * math.sin(h), z)]
        self._headings.points = tips
        bx, by = state.ball_pos.tolist()
        self._ball.pose.position = _point(bx, by, BALL_DIAMETER / 2)
        for m, (x, y) in zip(self._numbers, pos, strict=True):
            m.pose.position = _point(x, y, 2 * z + 1.0)
        left, right = state.score
        self._score.text = (f"left {left} : {right} right   cycle {state.cycle}   "
                            f"{state.play_mode.name.lower()}")
        return self._array
