# A distributed match: `psp-ros launch config/match.yaml`.
# Every key is optional; the defaults are documented in psp_ros/cli/launch.py
# (MatchLaunchConfig). Times are wall-clock seconds unless they count cycles.
seed: 1                  # spawns the physics, home and away streams (as the headless Match)
home: non-planning       # the brain each of our 11 player nodes runs its copy of
away: opp_a              # the opponent node's team: opp_a, opp_b, non-planning; external: your own node (examples/opponent_node.py)
mode: lockstep           # lockstep (step when every command is in) or realtime (100 ms cycles)
max_cycles: 3000         # TIME_OVER after this many cycles (300 s simulated)
sim_config: null         # simulator YAML; null = config/sim.yaml
lockstep_timeout: 60.0   # wait at most this long for a node (a crashed one is restarted and catches up), then no-ops and misses
startup_timeout: 60.0    # wait at most this long before kick-off for every node to answer
players_per_process: 1   # 1: 13 processes; 11: the 11 player nodes share one process
ros_domain_id: null      # null: the environment's ROS_DOMAIN_ID
namespace: /psp          # every node and topic of the match under it (/psp/world_state); another one (launch --namespace /m2) shares the domain with this match
pool: null               # planning home teams (psp, random-plans): plan pool; null = config/planning.yaml's
learning: null           # planning home teams: a learner YAML, or a mapping overriding config/learning.yaml
policy_in: null          # psp: a legacy policy YAML the players start from; null = theta 0
reset_trace: false       # psp with policy_in: keep theta, restart the trace and the estimate
plot_window: 30.0        # RUN_DIR/goal_rate.png: simulated seconds per window; 0 = no plot
respawn: 2               # restart a crashed player/opponent node up to this many times (0: never)
node_scheduling: batch   # players and opponent under SCHED_BATCH (they do not preempt the referee); normal: SCHED_OTHER
record: false            # true (or launch --record): the match's topics to RUN_DIR/bag (rosbag2, MCAP) from cycle 0
nodes: [referee, players, opponent]  # the parts this launcher starts (launch --nodes); the rest run on another host
checkpoint_every: 500    # cycles between every node's checkpoint (RUN_DIR/checkpoints): a crashed node, the referee too, resumes bit-identical; 0 = none
restart_silent: 15.0     # s a live node may hold up a cycle before the launcher restarts it (below lockstep_timeout); 0 = never
