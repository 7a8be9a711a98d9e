<?xml version="1.0"?>
<!--
  A distributed match on a full ROS 2 install: the same nodes with the same parameters as
  `psp-ros launch config/match.yaml` (docs/install.md).

    ros2 launch psp_ros match.launch.xml
    ros2 launch psp_ros match.launch.xml home:=psp away:=opp_b max_cycles:=20000 seed:=3
    ros2 launch psp_ros match.launch.xml -s      # every argument with its default

  The referee, 11 player processes (player_1 .. player_11) and the opponent, in the
  namespace /psp (the topic names of psp_ros/ros/topics.py), or namespace:=/m2 for a
  second match in the same ROS domain (its referee's clock then goes out on /m2/clock,
  not on the /clock every match shares). Each argument's default is
  config/match.yaml's (or, where that file is silent, the node's own default,
  psp_ros/ros/node_params.py); test/test_launch_file.py keeps them in step.

  What only `psp-ros launch` does (it has a run folder): the summary JSON file, the
  players' final status and policy files, checkpoints and restarts of crashed nodes, the
  live status line, the agreement check and `psp-ros swap-opponent`. Here the referee
  prints the end-of-match summary on the screen, the players and the opponent log to
  ~/.ros/log/, and every node ends at TIME_OVER.

  String arguments are passed quoted ('$(var sim_config)'): an empty one, or one that
  reads as a number, stays a string parameter. For the referee's opponent_node,
  chr(39) * 2 is that quoted empty string: with away:=external the referee takes the
  commands of the first node that publishes the right team's.
-->
<launch>
  <arg name="seed" default="1" description="match seed: spawns the physics, home and away streams (0..2^32-1)"/>
  <arg name="home" default="non-planning" description="the 11 players' team: psp, random-plans, non-planning, opp_a, opp_b, idle"/>
  <arg name="away" default="opp_a" description="the opponent's team: opp_a, opp_b, non-planning, ...; external: start none, your own node plays (examples/opponent_node.py)"/>
  <arg name="opponent" default="true" description="whether an opponent drives the right team (false: it stands still)"/>
  <arg name="mode" default="lockstep" description="lockstep (step when every command is in) or realtime"/>
  <arg name="max_cycles" default="3000" description="TIME_OVER after this many cycles (0: never)"/>
  <arg name="sim_config" default="" description="simulator YAML; empty: config/sim.yaml"/>
  <arg name="lockstep_timeout" default="60.0" description="s to wait for a node's command of a cycle, then a no-op (a miss)"/>
  <arg name="startup_timeout" default="60.0" description="s to wait before kick-off for every node to answer once"/>
  <arg name="cycle_period" default="0.1" description="realtime mode: wall-clock s per cycle"/>
  <arg name="pool" default="" description="planning home teams: plan pool (folder or .plan); empty: config/planning.yaml's"/>
  <arg name="learning" default="" description="planning home teams: learner YAML; empty: config/learning.yaml"/>
  <arg name="policy_in" default="" description="psp: a legacy policy YAML every player starts from; empty: theta 0"/>
  <arg name="reset_trace" default="false" description="psp with policy_in: keep theta, restart the trace and the estimate"/>
  <arg name="node_scheduling" default="batch" description="players and opponent under SCHED_BATCH (batch) or the normal policy (normal)"/>
  <arg name="namespace" default="/psp" description="ROS namespace of every node and topic of the match; matches under different namespaces share a ROS domain"/>

  <set_env name="PYTHONUNBUFFERED" value="1"/>
  <set_env name="PYTHONFAULTHANDLER" value="1"/>

  <node pkg="psp_ros" exec="psp-ros-referee" name="referee" namespace="$(var namespace)" output="screen">
    <param name="seed" value="$(var seed)"/>
    <param name="sim_config" value="'$(var sim_config)'"/>
    <param name="mode" value="$(var mode)"/>
    <param name="max_cycles" value="$(var max_cycles)"/>
    <param name="lockstep_timeout" value="$(var lockstep_timeout)"/>
    <param name="startup_timeout" value="$(var startup_timeout)"/>
    <param name="cycle_period" value="$(var cycle_period)"/>
    <param name="left_unums" value="[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]"/>
    <param name="expect_opponent" value="$(var opponent)"/>
    <param name="opponent_node" value="$(eval &quot;'opponent' if '$(var away)' != 'external' else chr(39) * 2&quot;)"/>
    <remap from="/clock" to="$(eval &quot;'/clock' if '$(var namespace)'.strip('/') == 'psp' else '/' + '$(var namespace)'.strip('/') + '/clock'&quot;)"/>
  </node>

  <group scoped="true">
    <set_env name="PSP_ROS_SCHED" value="$(var node_scheduling)"/>
    <set_parameter name="team" value="$(var home)"/>
    <set_parameter name="seed" value="$(var seed)"/>
    <set_parameter name="sim_config" value="'$(var sim_config)'"/>
    <set_parameter name="pool" value="'$(var pool)'"/>
    <set_parameter name="learning" value="'$(var learning)'"/>
    <set_parameter name="policy_in" value="'$(var policy_in)'"/>
    <set_parameter name="reset_trace" value="$(var reset_trace)"/>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_1" namespace="$(var namespace)"
          args="--unum 1" output="log">
      <param name="unum" value="1"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_2" namespace="$(var namespace)"
          args="--unum 2" output="log">
      <param name="unum" value="2"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_3" namespace="$(var namespace)"
          args="--unum 3" output="log">
      <param name="unum" value="3"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_4" namespace="$(var namespace)"
          args="--unum 4" output="log">
      <param name="unum" value="4"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_5" namespace="$(var namespace)"
          args="--unum 5" output="log">
      <param name="unum" value="5"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_6" namespace="$(var namespace)"
          args="--unum 6" output="log">
      <param name="unum" value="6"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_7" namespace="$(var namespace)"
          args="--unum 7" output="log">
      <param name="unum" value="7"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_8" namespace="$(var namespace)"
          args="--unum 8" output="log">
      <param name="unum" value="8"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_9" namespace="$(var namespace)"
          args="--unum 9" output="log">
      <param name="unum" value="9"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_10" namespace="$(var namespace)"
          args="--unum 10" output="log">
      <param name="unum" value="10"/>
    </node>
    <node pkg="psp_ros" exec="psp-ros-player" name="player_11" namespace="$(var namespace)"
          args="--unum 11" output="log">
      <param name="unum" value="11"/>
    </node>
  </group>

  <group scoped="true" if="$(eval &quot;'$(var opponent)'.lower() == 'true' and '$(var away)' != 'external'&quot;)">
    <set_env name="PSP_ROS_SCHED" value="$(var node_scheduling)"/>
    <node pkg="psp_ros" exec="psp-ros-opponent" name="opponent" namespace="$(var namespace)" output="log">
      <param name="team" value="$(var away)"/>
      <param name="seed" value="$(var seed)"/>
      <param name="sim_config" value="'$(var sim_config)'"/>
    </node>
  </group>
</launch>
