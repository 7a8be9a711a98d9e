name: kick_in
description: The left team plays the ball over the left touch line; the right team gets a kick-in where it went out, left players are kept 9.15 m away.
sim: {physics: {ball_rand: 0.0}}
players:
  - {side: left, unum: 7, pos: [10.0, 30.0]}
ball: {pos: [12.0, 32.5], vel: [0.0, 1.2]}
ball_owner: {side: left, unum: 7}
cycles: 5
expect:
  modes: [play_on, kick_in_right]
  final_mode: kick_in_right
  ball_pos: [12.0, 34.0]
  ball_tolerance: 0.5
  min_distance: {side: left, distance: 9.15}
