#!/usr/bin/env bash
# Shared memory against UDPv4 for graphs (a) and (b) (docs/performance.md, tried and left out).
# ROUNDS alternating rounds of
# measure_graph.py CYCLES HOME opp_a 1 for HOME in idle, non-planning, each once with
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (Fast DDS then uses shared memory) and once
# without (UDPv4). Run from the repository root: bash scripts/trials/shm_ab.sh [CYCLES] [ROUNDS]
cycles=${1:-2000}
rounds=${2:-4}
run_dir=$(mktemp -d)
for r in $(seq 1 "$rounds"); do
  for mode in udp shm; do
    if [ "$mode" = shm ]; then export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
    else unset ROS_AUTOMATIC_DISCOVERY_RANGE; fi
    for home in idle non-planning; do
      rate=$(ROS_DOMAIN_ID=203 .venv/bin/python scripts/trials/measure_graph.py "$cycles" "$home" \
             opp_a 1 "$run_dir/$mode-$home-$r" | tail -1 | awk '{print $NF}')
      echo "$r $mode $home $rate"
    done
  done
done
