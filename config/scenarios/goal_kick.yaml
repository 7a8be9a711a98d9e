name: goal_kick
description: A left attacker shoots wide over the goal line; the right team takes a goal kick from the corner of its goal area.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [50.0, -12.0], vel: [2.0, 0.0]}
ball_owner: {side: left, unum: 9}
cycles: 5
expect:
  modes: [play_on, goal_kick_right]
  ball_pos: [47.0, -9.16]
  min_distance: {side: left, distance: 9.15}
