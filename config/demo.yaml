# The main job (`make demo`): `psp-ros launch config/demo.yaml`.
# PSP learning against OppA as the distributed team: the referee, 11 player
# processes (each its own rclpy node and its own copy of the GPOMDP learner) and the
# opponent node: 13 processes, stepped in lockstep. 3600 cycles = 6 simulated
# minutes; at about 360 cycles/s on 2 cores the whole run, start-up included, takes
# about 25 s. It prints a live status line (cycle, score, goals per 100 s,
# theta, whether the 11 learners agree), then the final score, theta, the agreement
# check and the path of the goal-rate PNG in the run folder (runs/<timestamp>/).
# Keys: see config/match.yaml and psp_ros/cli/launch.py (MatchLaunchConfig).
seed: 1
home: psp                # every player node runs its own copy of the PSP team
away: opp_a
mode: lockstep
max_cycles: 3600         # TIME_OVER after 6 simulated minutes
players_per_process: 1   # 13 processes: referee, player_1..player_11, opponent
lockstep_timeout: 60.0   # a crashed node is restarted and catches up within it; a miss would change the match
startup_timeout: 60.0
# config/learning.yaml updates theta every 3000 cycles (5 simulated minutes) with
# step size 10000: in a 6-minute match theta would move once. Here it updates every
# 300 cycles with step size 3000, so theta moves about 12 times, each step 0.3 of the
# file's (step size per update 3000/300 = 10 against 10000/3000 = 3.3: over the same
# simulated time it moves about three times as far); every other learner setting is
# the file's. Six minutes are far too few to learn an opponent: the demo shows 11
# learners learning in step, not what they learn. At seed 1 theta ends near
# (-2.8, +6.8, +1.0), toward the right wing (13-0 against opp_a); the
# 20-hour runs of the experiments take it toward the centre against opp_a (docs/experiments.md,
# Results).
learning:
  update_every: 300
  step_size: 3000.0
plot_window: 30.0        # goal-rate PNG: goals per 100 s over windows of 30 simulated s
