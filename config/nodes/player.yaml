# Parameters of a player node (psp_ros/ros/player_node.py), for
#   python -m psp_ros.ros.player_node --ros-args --params-file config/nodes/player.yaml -p unum:=7
# or every node of `python -m psp_ros.ros.players_node --unums 1-11 --ros-args --params-file ...`.
/**:
  ros__parameters:
    unum: 1                  # 1..11 (players_node sets it per node)
    team: non-planning       # a registered team (see `psp-ros match --help`) or idle
    seed: 1                  # the match seed: the home team's stream is derived from it
    sim_config: ""           # simulator YAML; "" = config/sim.yaml
    exit_on_time_over: true  # end the node when the referee reports TIME_OVER
