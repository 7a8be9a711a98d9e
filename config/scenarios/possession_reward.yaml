name: possession_reward
description: With possession_opp_half 0.01, every cycle of play on with a left player on the ball in the right half earns 0.01 (5 cycles, 0.05); no goal reward without a goal.
sim: {physics: {ball_rand: 0.0}, reward: {possession_opp_half: 0.01}}
players:
  - {side: left, unum: 9, pos: [30.0, 25.0]}
ball: {pos: [30.5, 25.0]}
ball_owner: {side: left, unum: 9}
cycles: 5
expect:
  final_mode: play_on
  score: [0, 0]
  reward_total: 0.05
