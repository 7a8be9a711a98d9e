# Parameters of the opponent node (psp_ros/ros/opponent_node.py), for
#   python -m psp_ros.ros.opponent_node --ros-args --params-file config/nodes/opponent.yaml
/**:
  ros__parameters:
    team: opp_a              # a registered team: opp_a | opp_b | non-planning | idle | ...
    seed: 1                  # the match seed: the away team's stream is derived from it
    sim_config: ""           # simulator YAML; "" = config/sim.yaml
    exit_on_time_over: true  # end the node when the referee reports TIME_OVER
