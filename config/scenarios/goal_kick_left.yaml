name: goal_kick_left
description: A right attacker shoots wide over the left goal line; the left team takes a goal kick from the corner of its goal area.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [-50.0, 12.0], vel: [-2.0, 0.0]}
ball_owner: {side: right, unum: 9}
cycles: 5
expect:
  modes: [play_on, goal_kick_left]
  final_mode: goal_kick_left
  ball_pos: [-47.0, 9.16]
  min_distance: {side: right, distance: 9.15}
