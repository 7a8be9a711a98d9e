name: possession_own_half
description: The same possession in the left team's own half earns nothing.
sim: {physics: {ball_rand: 0.0}, reward: {possession_opp_half: 0.01}}
players:
  - {side: left, unum: 9, pos: [-30.0, 25.0]}
ball: {pos: [-29.5, 25.0]}
ball_owner: {side: left, unum: 9}
cycles: 5
expect:
  final_mode: play_on
  score: [0, 0]
  reward_total: 0.0
