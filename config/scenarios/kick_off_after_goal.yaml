name: kick_off_after_goal
description: After a goal by the left team, the right (conceding) team kicks off from the centre with both teams in their own halves.
sim: {physics: {ball_rand: 0.0}, rules: {goal_pause_cycles: 20}}
ball: {pos: [48.0, 0.0], vel: [2.5, 0.0]}
ball_owner: {side: left, unum: 9}
cycles: 30
expect:
  modes: [play_on, goal_left, kick_off_right]
  final_mode: kick_off_right
  score: [1, 0]
  ball_pos: [0.0, 0.0]
  own_halves: true
  min_distance: {side: left, distance: 9.15}
