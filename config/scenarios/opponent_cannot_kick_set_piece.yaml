name: opponent_cannot_kick_set_piece
description: During the left team's corner kick, a right player next to the ball cannot kick it.
play_mode: corner_kick_left
players:
  - {side: right, unum: 2, pos: [50.8, 33.0], heading: 3.14159}
ball: {pos: [51.5, 33.0]}
commands:
  - {cycle: 0, side: right, unum: 2, kind: kick, power: 100, direction: 0.0}
cycles: 2
expect:
  final_mode: corner_kick_left
  ball_pos: [51.5, 33.0]
  ball_tolerance: 0.01
