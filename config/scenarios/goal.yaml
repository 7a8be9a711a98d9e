name: goal
description: A shot crosses the goal line between the posts; left scores and gets reward 1.
sim: {physics: {ball_rand: 0.0}}
ball: {pos: [48.0, 1.0], vel: [2.5, 0.0]}
ball_owner: {side: left, unum: 9}
cycles: 5
expect:
  modes: [play_on, goal_left]
  score: [1, 0]
  reward_total: 1.0
