# Parameters of the opponent node (psp_ros/ros/opponent_node.py), for
#   python -m psp_ros.ros.opponent_node --ros-args --params-file config/nodes/opponent.yaml
/**:
  ros__parameters:
    team: opp_a              # a registered team: opp_a | opp_b | non-planning | idle | ...
    seed: 1                  # the match seed: the away team's stream is derived from it
    sim_config: ""           # simulator YAML; "" = config/sim.yaml
    checkpoint_dir: ""       # this node's checkpoints (how it comes back from a crash); "" = none
    checkpoint_every: 500    # cycles between checkpoints (the same for every node of the match)
    exit_on_time_over: true  # end the node when the referee reports TIME_OVER
