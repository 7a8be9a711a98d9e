# Fig. 4 of the paper: planning without learning (a random choice among the active
# plans) against pure individual skills, against OppA, pool30.
title: "Fig. 4: planning without learning vs individual skills (OppA, 30 plans)"
opponent: opp_a
hours: 20
window_minutes: 15
seeds: [1, 2, 3, 4, 5]
methods:
  - {name: non-planning, team: non-planning}
  - {name: random-plans, team: random-plans, pool: plans/pool30}
paper:
  non-planning: "about 5.5-6 goals per 100 s, flat"
  random-plans: "slightly above non-planning, with larger fluctuation"
