# Fig. 5: PSP against OppA with 30 plans, beside both baselines. Saves each seed's
# learned policy for fig6 and fig7.
title: "Fig. 5: PSP vs planning without learning vs individual skills (OppA, 30 plans)"
opponent: opp_a
hours: 20
window_minutes: 15
seeds: [1, 2, 3, 4, 5]
methods:
  - {name: psp, team: psp, pool: plans/pool30}
  - {name: random-plans, team: random-plans, pool: plans/pool30}
  - {name: non-planning, team: non-planning}
paper:
  psp: "slow for ~4 h, then rises from ~6 to more than 7.5 goals per 100 s"
  random-plans: "about 6 goals per 100 s"
  non-planning: "about 5.5-6 goals per 100 s"
