# Parameters of a player node (psp_ros/ros/player_node.py), for
#   python -m psp_ros.ros.player_node --ros-args --params-file config/nodes/player.yaml -p unum:=7
# or every node of `python -m psp_ros.ros.players_node --unums 1-11 --ros-args --params-file ...`.
/**:
  ros__parameters:
    unum: 1                  # 1..11 (players_node sets it per node)
    team: non-planning       # a registered team (see `psp-ros match --help`), idle among them
    seed: 1                  # the match seed: the home team's stream is derived from it
    sim_config: ""           # simulator YAML; "" = config/sim.yaml
    pool: ""                 # planning teams: plan pool (folder or .plan); "" = config/planning.yaml's
    learning: ""             # planning teams: learner YAML; "" = config/learning.yaml
    policy_in: ""            # psp: legacy policy YAML to start from; "" = theta 0
    reset_trace: false       # psp, with policy_in: keep theta, restart the trace and Delta
    final_status_dir: ""     # existing folder for final_status_player_N.json (and the policy)
    checkpoint_dir: ""       # this node's checkpoints (how it comes back from a crash); "" = none
    checkpoint_every: 500    # cycles between checkpoints (the same for every node of the match)
    exit_on_time_over: true  # end the node when the referee reports TIME_OVER
