name: corner_kick
description: A right defender puts the ball over his own goal line beside the goal; the left team takes a corner from the nearest corner.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [50.0, 12.0], vel: [2.0, 0.0]}
ball_owner: {side: right, unum: 3}
cycles: 5
expect:
  modes: [play_on, corner_kick_left]
  ball_pos: [51.5, 33.0]
  min_distance: {side: right, distance: 9.15}
