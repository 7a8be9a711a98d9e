# The main job (`make demo`): `psp-ros launch config/demo.yaml`.
# PSP learning against OppA as the distributed team: the referee, 11 player
# processes (each its own rclpy node and its own copy of the GPOMDP learner) and the
# opponent node: 13 processes, stepped in lockstep. 3600 cycles = 6 simulated
# minutes; at about 210 cycles/s on 2 cores the whole run, start-up included, takes
# about half a minute. It prints a live status line (cycle, score, goals per 100 s,
# theta, whether the 11 learners agree), then the final score, theta, the agreement
# check and the path of the goal-rate PNG in the run folder (runs/<timestamp>/).
# Keys: see config/match.yaml and psp_ros/cli/launch.py (MatchLaunchConfig).
seed: 1
home: psp                # every player node runs its own copy of the PSP team
away: opp_a
mode: lockstep
max_cycles: 3600         # TIME_OVER after 6 simulated minutes
players_per_process: 1   # 13 processes: referee, player_1..player_11, opponent
lockstep_timeout: 2.0    # generous: a miss would change the match (and is counted)
startup_timeout: 60.0
# config/learning.yaml updates theta every 100 decisions, and a 6-minute match has
# 45-60: theta would never move. Here it updates every 10 decisions, so the demo
# shows learning (theta moves 4-5 times); every other learner setting is the file's.
learning:
  update_every: 10
plot_window: 30.0        # goal-rate PNG: goals per 100 s over windows of 30 simulated s
