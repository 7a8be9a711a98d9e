# Parameters of the referee node (psp_ros/ros/referee_node.py), for
#   python -m psp_ros.ros.referee_node --ros-args --params-file config/nodes/referee.yaml
# Every parameter has a declared range; a value outside it is refused at start-up.
/**:
  ros__parameters:
    seed: 1                  # 0..2^32-1: spawns the physics, home and away streams
    sim_config: ""           # simulator YAML; "" = config/sim.yaml
    mode: lockstep           # lockstep | realtime
    max_cycles: 3000         # TIME_OVER after this many cycles; 0 = never
    lockstep_timeout: 60.0   # s (0.001..600): wait for a node this long, then no-ops + misses
    startup_timeout: 60.0    # s (0..3600): wait before kick-off for every node to answer once
    cycle_period: 0.1        # s (0.001..10): realtime mode only
    left_unums: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]  # left players that have a node
    expect_opponent: true    # an opponent node drives the right team
    opponent_node: opponent  # the node whose commands drive the right team; "" = the first to publish them (your own: away external)
    diagnostics_period: 1.0  # s between /diagnostics messages
    wait_for_recorder: ""    # a psp-ros bag record node name, or any: before kick-off, wait until it has cycle 0
    markers_period: 0.1      # s (0..3600) between /psp/markers, sent while subscribed; 0 = none
    summary_path: ""         # also write the end-of-match summary JSON here
    linger: 0.5              # s to stay up after TIME_OVER
    checkpoint_dir: ""       # save the match here every checkpoint_every cycles; "" = no checkpoints
    checkpoint_every: 500    # cycles between checkpoints (the same for every node of the match)
    resume: false            # start from the latest checkpoint in checkpoint_dir (a restarted referee)
    silent_after: 5.0        # s (0.1..3600) a node may hold up a cycle before /diagnostics names it silent
