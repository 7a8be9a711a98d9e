# PSP learner (psp_ros/learning/config.py: LearnerConfig). Every agent of the team must
# load the same values and the same seed, or their choices and theta drift apart.

# What t counts. "cycle" (default): simulation cycles, the POMDP's own time step, and
# R(U_t) is the reward of cycle t; the score is the choice's at a decision cycle and 0
# in between. "decision": decision points, and R(U_t) is the reward summed from
# decision t to decision t+1; that optimises goals per decision, not per second, and
# was measured to prefer plans that score per decision but take longer (theta moved
# while the goal rate fell), so it is kept for comparison only.
time_index: cycle
# Discount of the eligibility trace z, in [0, 1); the paper uses 0.95. Per cycle, a
# goal credits the choices of the last few seconds (0.95^50 = 0.08 after 5 s).
gamma: 0.95
# K: steps of t between theta updates (0 or 1 = online, after every step): 3000 cycles
# = 5 simulated minutes, about 12-25 goals.
update_every: 3000
# alpha in theta <- theta + alpha * Delta (> 0). Delta is a mean over K cycles in which
# a goal comes every 200-700 cycles, so it is small: each goal moves theta by about
# (alpha / K) * z, with z ~ 0.1-0.5. Scale alpha with K to keep alpha / K (here 10).
# Against opp_b (under half of opp_a's goals) this is slow: in fig7 theta climbs the
# fixed-theta landscape but is still climbing after 20 h. 90000 was faster on one seed
# and noisier on others: 20-hour averages 1.17-1.40 goals per 100 s on four seeds,
# 1.23-1.40 at 30000 (both from the fig6 policies of the opp_a before this one);
# 300000 jumps across the cap's ball between updates (README, Fig. 7, has the commands).
# Measured (6 simulated hours, seeds 1-2, against an OppA with an empty centre): theta
# moved to the centre, (-6.4, -6.1, +5.4) and (-7.4, -6.5, +5.5), and the goal rate rose
# from 3.6-3.8 to 3.8-3.9 goals per 100 s; fixed theta there: 0 gives 3.5, centre 3.9.
step_size: 30000.0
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
# wing plan; with 10 it rises all through fig7, from 0.74 to 1.32. Against opp_a a fixed
# theta of norm 11 (-8, -8, 0) scores within 2 % of one of norm 23 (-16, -16, 0):
# 3.60-3.74 and 3.67-3.81 (psp-ros match --theta, README).
max_theta_norm: 10.0
# Restart Delta's running average after each update (each update uses the last K
# steps only). false averages from the start, so Delta goes stale as theta moves.
reset_delta_after_update: true
