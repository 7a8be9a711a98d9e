# PSP learner (psp_ros/learning/config.py: LearnerConfig). Every agent of the team must
# load the same values and the same seed, or their choices and theta drift apart.

# Discount of the eligibility trace z, in [0, 1); the paper uses 0.95. In units of t:
# with time_index "decision", credit for a reward reaches ~20 decisions back.
gamma: 0.95
# alpha in theta <- theta + alpha * Delta (> 0). Measured: with 0.5 theta hardly moves
# in 20 simulated hours (rewards are rare, feature spreads 0.1-0.6); 50 moves it by a
# few units within hours. Scale by 1/s^2 for features s times larger.
step_size: 50.0
# K: steps of t between theta updates (0 or 1 = online, after every step).
update_every: 100
# What t counts. "decision": decision points (forced choices included), and R(U_t) is
# the reward summed from decision t to decision t+1. "cycle": simulation cycles, and
# R(U_t) is the reward of cycle t.
time_index: decision
# Boltzmann temperature T: mu(phi) ∝ exp(theta · f(phi) / T), > 0.
temperature: 1.0
# Initial weights (left sideline, right sideline, opponent goal); zeros = uniform
# choice among active plans, the paper's "planning without learning".
theta_init: [0.0, 0.0, 0.0]
# Length of the feature vector f(phi).
n_features: 3
# Optional cap on |theta| (rescaled onto the ball after each update); null = none.
max_theta_norm: null
# Restart Delta's running average after each update (each update uses the last K
# steps only). false averages from the start, so Delta goes stale as theta moves.
reset_delta_after_update: true
