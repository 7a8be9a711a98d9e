# Planning teams (psp_ros/teams/planning.py: PlanningConfig). The learner's settings
# are in learning.yaml. Every player of the team must load the same values.

# Plan pool: a directory of .plan files (and the pools its pool.yaml includes) or one
# .plan file; relative paths are from config/.
pool: plans/pool30
# learn = PSP (Boltzmann policy + GPOMDP); random = planning without learning.
chooser: learn
# A stage running longer than this (cycles) is abandoned: no plan can deadlock.
stage_timeout_cycles: 100
# Cycles before looking for a plan again after one ended or when none was active.
retry_cycles: 5
# Restart the learner's eligibility trace after every goal (a new kick-off).
end_episode_on_goal: true
# A running plan gives way to the individual skills, which shoot, when one of ours has
# the ball within this many metres of the opponent goal (the non-planning team's
# shooting range); null: plans never give way. Measured (1 h, seed 1, pool30): random
# plans vs OppA 4.53 goals/100 s without it, 5.31 with it (non-planning 5.78).
shot_range: 22.0
