# Planning teams (psp_ros/teams/planning.py: PlanningConfig). The learner's settings
# are in learning.yaml. Every player of the team must load the same values.

# Plan pool: a directory of .plan files (or one file); relative paths are from config/.
pool: plans/pool30
# learn = PSP (Boltzmann policy + GPOMDP); random = planning without learning.
chooser: learn
# A stage running longer than this (cycles) is abandoned: no plan can deadlock.
stage_timeout_cycles: 100
# Cycles before looking for a plan again after one ended or when none was active.
retry_cycles: 5
# Restart the learner's eligibility trace after every goal (a new kick-off).
end_episode_on_goal: true
