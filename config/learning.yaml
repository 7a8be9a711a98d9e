# PSP learner (psp_ros/learning/config.py: LearnerConfig). Every agent of the team must
# load the same values and the same seed, or their choices and theta drift apart.

# What t counts. "cycle" (default): simulation cycles, the POMDP's own time step, and
# R(U_t) is the reward of cycle t; the score is the choice's at a decision cycle and 0
# in between. "decision": decision points, and R(U_t) is the reward summed from
# decision t to decision t+1; that optimises goals per decision, not per second, and
# was measured to prefer plans that score per decision but take longer (theta moved
# while the goal rate fell), so it is kept for comparison only.
time_index: cycle
# Discount of the eligibility trace z, in [0, 1); the paper uses 0.95. With
# trace_decay "decision" it applies per decision: a goal credits the choices since the
# kick-off (the trace restarts after every goal), the last ones most.
gamma: 0.95
# When z decays: "decision" (only at cycles with a decision) or "step" (every cycle).
# With "step", 0.95 per cycle, a goal scored 8 s after a plan was chosen credits that
# choice at 0.95^80 = 0.02, so nearly all the credit went to the last choice before the
# shot; against opp_b fig7 then climbed from 0.74 to only 1.32 in 20 h.
trace_decay: decision
# Reward baseline: each cycle's reward minus b, the running mean reward per cycle
# (exact mean over the first N cycles, then exponential with rate 1/N; 0 = none).
# With trace_decay "decision" this charges each choice the goal rate for the time it
# takes: the average-reward (semi-Markov) gradient, goals per second, not per plan.
# 20000 cycles = 33 simulated minutes: 65-80 goals against opp_a, 20-30 against opp_b
# (which concede about 3.4-4.0 and 1-1.5 goals per 100 s to psp, docs/experiments.md).
baseline_steps: 20000
# K: steps of t between theta updates (0 or 1 = online, after every step): 3000 cycles
# = 5 simulated minutes, about 10-12 goals against opp_a, 3-5 against opp_b.
update_every: 3000
# alpha in theta <- theta + alpha * Delta (> 0). Delta is a mean over K cycles in which
# a goal comes every 255-305 cycles (opp_a) or 650-1000 (opp_b), so each goal moves
# theta by about (alpha / K) z: scale alpha with K. Measured with the trace and
# baseline above (20 simulated h, fig5 from theta 0 on 3 seeds against the opp_a
# before commit cc6d6c9, which pressed its wings 30 cycles and its centre 8; fig7 on 5
# from the fig6 policies of commit 3472321, learned with the per-cycle trace, against
# the opp_b of that commit, which pressed only |y| < 10; mean goals per 100 s over the
# last 5 h;
# docs/learning.md, Options, has how to rerun these trials):
#   alpha  30000: fig5 2 seeds averaged 3.17-3.20 over 20 h (one went to the left
#                 wing); fig7 1.73 +- 0.10
#   alpha  10000: fig5 3.66 +- 0.31; fig7 1.78 +- 0.10
#   alpha   3000: fig5 3.69 +- 0.12; fig7 1.78 +- 0.11, each seed settling on one
#                 wing, and the right wing pays less (20-hour averages 1.55-1.84)
step_size: 10000.0
# Boltzmann temperature T: mu(phi) ∝ exp(theta · f(phi) / T), > 0.
temperature: 1.0
# Initial weights (left sideline, right sideline, opponent goal); zeros = uniform
# choice among active plans, the paper's "planning without learning".
theta_init: [0.0, 0.0, 0.0]
# Length of the feature vector f(phi).
n_features: 3
# Cap on |theta| (rescaled onto the ball after each update); null = none (the paper
# has none). 10 keeps the policy stochastic enough to adapt to a new opponent: with
# null, the policy fig6 learns against opp_a (|theta| about 24) stayed at 0.3 goals per
# 100 s against opp_b in fig7 for 20 h, its gradient vanishing since it never tried a
# wing plan; with 10 it rose all through fig7 (0.74 to 1.32, with the per-cycle trace
# of then), and with the present trace it passes planning without learning within an
# hour (0.82 to 1.56 against the present opp_b, docs/experiments.md). Against opp_a a fixed
# theta of norm 11 (-8, -8, 0) scores within about 1 % of one of norm 23 (-16, -16, 0):
# 3.84-3.97 and 3.89-4.00 (psp-ros match --theta, docs/experiments.md).
max_theta_norm: 10.0
# Restart Delta's running average after each update (each update uses the last K
# steps only). false averages from the start, so Delta goes stale as theta moves.
reset_delta_after_update: true
