name: post
description: A shot hits the left post of the right goal and bounces back into play; no goal.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [47.0, 7.08], vel: [2.0, 0.0]}
ball_owner: {side: left, unum: 9}
cycles: 6
expect:
  final_mode: play_on
  score: [0, 0]
  ball_vel_x_sign: -1
