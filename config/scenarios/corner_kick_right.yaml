name: corner_kick_right
description: A left defender puts the ball over his own goal line beside the goal; the right team takes a corner from the nearest corner.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [-50.0, -12.0], vel: [-2.0, 0.0]}
ball_owner: {side: left, unum: 3}
cycles: 5
expect:
  modes: [play_on, corner_kick_right]
  final_mode: corner_kick_right
  ball_pos: [-51.5, -33.0]
  min_distance: {side: left, distance: 9.15}
