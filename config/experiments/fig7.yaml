# Fig. 7: PSP against OppB with 45 plans, starting from the legacy policy (learned
# against OppA in fig6), beside planning without learning.
title: "Fig. 7: PSP vs planning without learning (OppB, 45 plans)"
opponent: opp_b
hours: 20
window_minutes: 15
seeds: [1, 2, 3, 4, 5]
methods:
  - {name: psp, team: psp, pool: plans/pool45, policy_from: {experiment: fig6, method: psp-pool45}, reset_trace: true}
  - {name: random-plans, team: random-plans, pool: plans/pool45}
paper:
  psp: "from below 2 to just under 3 goals per 100 s after about 8 h"
  random-plans: "fewer than 2 goals per 100 s"
