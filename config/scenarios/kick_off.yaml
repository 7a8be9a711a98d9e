name: kick_off
description: The match starts in before_kick_off, moves to kick_off_left, and play_on starts when the left player kicks the ball.
play_mode: before_kick_off
players:
  - {side: left, unum: 10, pos: [-0.6, 0.0], heading: 0.0}
ball: {pos: [0.0, 0.0]}
commands:
  - {cycle: 2, side: left, unum: 10, kind: kick, power: 60, direction: 0.0}
cycles: 5
expect:
  modes: [before_kick_off, kick_off_left, play_on]
  final_mode: play_on
