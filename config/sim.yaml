# Simulator configuration: rcssserver defaults (server.conf names where they exist).
# Units: metres, metres per cycle, radians; one cycle = 100 ms.
# Any key left out keeps the default documented in psp_ros/sim/config.py.
pitch:
  length: 105.0
  width: 68.0
  goal_width: 14.02
physics:
  ball_size: 0.085
  ball_decay: 0.94
  ball_speed_max: 3.0
  ball_accel_max: 2.7
  ball_rand: 0.05
  player_size: 0.3
  player_decay: 0.4
  player_speed_max: 1.05
  player_accel_max: 1.0
  player_rand: 0.1
  dash_power_rate: 0.006
  inertia_moment: 5.0
  kickable_margin: 0.7
  kick_power_rate: 0.027
rules:
  goal_pause_cycles: 50
  set_piece_timeout_cycles: 100
  set_piece_distance: 9.15
reward:
  goal_for: 1.0       # the paper: reward 1 when our team scores
  goal_against: 0.0
  possession_opp_half: 0.0
observation:
  enabled: false
  quantize_step: 0.1
