name: kick_in_left
description: The right team plays the ball over the lower touch line; the left team gets a kick-in where it went out, right players are kept 9.15 m away.
sim: {physics: {ball_rand: 0.0}}
players:
  - {side: right, unum: 7, pos: [-10.0, -30.0]}
ball: {pos: [-12.0, -32.5], vel: [0.0, -1.2]}
ball_owner: {side: right, unum: 7}
cycles: 5
expect:
  modes: [play_on, kick_in_left]
  final_mode: kick_in_left
  ball_pos: [-12.0, -34.0]
  ball_tolerance: 0.5
  min_distance: {side: right, distance: 9.15}
