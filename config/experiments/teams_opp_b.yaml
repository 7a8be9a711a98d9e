# The three teams against opp_b for one simulated hour (issue 3's comparison; quick).
title: "non-planning vs random-plans vs PSP against opp_b (30 plans, 1 h)"
opponent: opp_b
hours: 1
window_minutes: 15
seeds: [1, 2, 3]
methods:
  - {name: non-planning, team: non-planning}
  - {name: random-plans, team: random-plans, pool: plans/pool30}
  - {name: psp, team: psp, pool: plans/pool30}
