name: goal_right
description: The right team scores into the left goal; with goal_against -1 the left team's reward is -1, and the left (conceding) team kicks off.
sim: {physics: {ball_rand: 0.0}, rules: {goal_pause_cycles: 20}, reward: {goal_against: -1.0}}
ball: {pos: [-48.0, -1.0], vel: [-2.5, 0.0]}
ball_owner: {side: right, unum: 9}
cycles: 30
expect:
  modes: [play_on, goal_right, kick_off_left]
  final_mode: kick_off_left
  score: [0, 1]
  reward_total: -1.0
  ball_pos: [0.0, 0.0]
  own_halves: true
  min_distance: {side: right, distance: 9.15}
