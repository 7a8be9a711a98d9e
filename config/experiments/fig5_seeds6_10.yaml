# Fig. 5 again on seeds 6-10: how much of fig5's verdict is its seeds. Saves its own
# policies (fig6 and fig7 read fig5's). At full budget: the last 5 h apart as in fig5, the
# last hour not (PSP 3.89 +- 0.31 against random-plans 3.46 +- 0.21), PSP's hourly
# interval above both baselines' in 16 of the 20 hours (scripts/trials/hours_apart.py;
# docs/experiments.md, Fig. 5).
title: "Fig. 5, seeds 6-10: PSP vs planning without learning vs individual skills (OppA, 30 plans)"
opponent: opp_a
hours: 20
window_minutes: 15
seeds: [6, 7, 8, 9, 10]
methods:
  - {name: psp, team: psp, pool: plans/pool30}
  - {name: random-plans, team: random-plans, pool: plans/pool30}
  - {name: non-planning, team: non-planning}
paper:
  psp: "slow for ~4 h, then rises from ~6 to more than 7.5 goals per 100 s"
  random-plans: "about 6 goals per 100 s"
  non-planning: "about 5.5-6 goals per 100 s"
