#!/bin/bash
# Two home teams in (b) or (c), interleaved (session 14):
#   bash docs/trials/ab_homes.sh CYCLES ROUNDS HOME1 HOME2 [PLAYERS_PER_PROCESS]
# Each round runs measure_graph.py for both homes against opp_a, alternating which goes
# first; prints every rate. Run from the repo root with the venv's python on PATH.
CYC=$1; R=$2; H1=$3; H2=$4; PPP=${5:-1}
for i in $(seq 1 "$R"); do
  if [ $((i % 2)) = 1 ]; then order="$H1 $H2"; else order="$H2 $H1"; fi
  for h in $order; do
    rate=$(python docs/trials/measure_graph.py "$CYC" "$h" opp_a "$PPP" "/tmp/ab_homes_$h" | tail -1 | awk '{print $NF}')
    echo "$h $rate"
  done
done
