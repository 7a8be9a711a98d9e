# Fig. 6: 30 vs 45 plans under the legacy policy learned in fig5 (run fig5 first).
title: "Fig. 6: PSP with 30 vs 45 plans from the legacy policy (OppA)"
opponent: opp_a
hours: 20
window_minutes: 15
seeds: [1, 2, 3, 4, 5]
methods:
  - {name: psp-pool30, team: psp, pool: plans/pool30, policy_from: {experiment: fig5, method: psp}}
  - {name: psp-pool45, team: psp, pool: plans/pool45, policy_from: {experiment: fig5, method: psp}}
paper:
  psp-pool30: "about 7.5 goals per 100 s"
  psp-pool45: "slightly better than 30 plans"
