# A player's learner and plan state after a decision point, published on
# /psp/left/player_N/psp_status. For monitoring that the 11 learners agree;
# nothing learns from it.

std_msgs/Header header  # stamp = simulated time of the decision
uint8 side              # team, PlayerState.SIDE_LEFT or PlayerState.SIDE_RIGHT
uint8 unum              # uniform number, 1..11
uint64 decision_index   # number of decisions taken so far by this learner
int32 plan_id           # index of the running plan in the plan pool, -1 when none runs
string plan_name        # name of the running plan, empty when none runs
int32 stage             # index of the running stage of the plan, -1 when none runs
float64[] theta         # the policy weights (one per plan feature), dimensionless
string[] roles          # who plays which role of the running plan: "ROLE=UNUM" (uniform numbers 1..11), in the plan's role order; empty when none runs
string digest           # hex digest of the learner state (theta, decision index, running plan)
