<?xml version="1.0" encoding="UTF-8"?>
<!-- An SROS2 access-control policy for one psp_ros match in the /psp namespace: which
     node may publish and subscribe to which topic. The PyPI wheels have no DDS
     Security; on a full ROS 2 install, build keys and permissions from it with
     `ros2 security create_enclave` and `ros2 security create_permission`, and run each
     node in its enclave /psp/NODE (the ros-args option enclave; docs/ros.md, "What is
     protected").
     Each profile should also include ROS 2's common node rules (rosout, parameter
     events and services: sros2's policies/common/node.xml). test/ros/test_security_policy.py
     checks it against the topics the nodes create. -->
<policy version="0.2.0">
  <enclaves>
    <enclave path="/psp/referee">
      <profiles>
        <profile ns="/psp" node="referee">
          <topics publish="ALLOW">
            <topic>/psp/world_state</topic>
            <topic>/clock</topic>
            <topic>/diagnostics</topic>
            <topic>/psp/markers</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/left/player_1/command</topic>
            <topic>/psp/left/player_2/command</topic>
            <topic>/psp/left/player_3/command</topic>
            <topic>/psp/left/player_4/command</topic>
            <topic>/psp/left/player_5/command</topic>
            <topic>/psp/left/player_6/command</topic>
            <topic>/psp/left/player_7/command</topic>
            <topic>/psp/left/player_8/command</topic>
            <topic>/psp/left/player_9/command</topic>
            <topic>/psp/left/player_10/command</topic>
            <topic>/psp/left/player_11/command</topic>
            <topic>/psp/right/command</topic>
            <topic>/psp/recorder/startup</topic>
            <topic>/psp/launcher/opponent</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_1">
      <profiles>
        <profile ns="/psp" node="player_1">
          <topics publish="ALLOW">
            <topic>/psp/left/player_1/command</topic>
            <topic>/psp/left/player_1/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_2">
      <profiles>
        <profile ns="/psp" node="player_2">
          <topics publish="ALLOW">
            <topic>/psp/left/player_2/command</topic>
            <topic>/psp/left/player_2/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_3">
      <profiles>
        <profile ns="/psp" node="player_3">
          <topics publish="ALLOW">
            <topic>/psp/left/player_3/command</topic>
            <topic>/psp/left/player_3/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_4">
      <profiles>
        <profile ns="/psp" node="player_4">
          <topics publish="ALLOW">
            <topic>/psp/left/player_4/command</topic>
            <topic>/psp/left/player_4/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_5">
      <profiles>
        <profile ns="/psp" node="player_5">
          <topics publish="ALLOW">
            <topic>/psp/left/player_5/command</topic>
            <topic>/psp/left/player_5/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_6">
      <profiles>
        <profile ns="/psp" node="player_6">
          <topics publish="ALLOW">
            <topic>/psp/left/player_6/command</topic>
            <topic>/psp/left/player_6/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_7">
      <profiles>
        <profile ns="/psp" node="player_7">
          <topics publish="ALLOW">
            <topic>/psp/left/player_7/command</topic>
            <topic>/psp/left/player_7/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_8">
      <profiles>
        <profile ns="/psp" node="player_8">
          <topics publish="ALLOW">
            <topic>/psp/left/player_8/command</topic>
            <topic>/psp/left/player_8/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_9">
      <profiles>
        <profile ns="/psp" node="player_9">
          <topics publish="ALLOW">
            <topic>/psp/left/player_9/command</topic>
            <topic>/psp/left/player_9/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_10">
      <profiles>
        <profile ns="/psp" node="player_10">
          <topics publish="ALLOW">
            <topic>/psp/left/player_10/command</topic>
            <topic>/psp/left/player_10/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/player_11">
      <profiles>
        <profile ns="/psp" node="player_11">
          <topics publish="ALLOW">
            <topic>/psp/left/player_11/command</topic>
            <topic>/psp/left/player_11/psp_status</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/opponent">
      <profiles>
        <profile ns="/psp" node="opponent">
          <topics publish="ALLOW">
            <topic>/psp/right/command</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/psp/world_state</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
    <enclave path="/psp/launcher">
      <profiles>
        <profile ns="/psp" node="launcher">
          <topics publish="ALLOW">
            <topic>/psp/launcher/swap_result</topic>
            <topic>/psp/launcher/opponent</topic>
          </topics>
          <topics subscribe="ALLOW">
            <topic>/diagnostics</topic>
            <topic>/psp/launcher/swap</topic>
            <topic>/psp/left/player_1/psp_status</topic>
            <topic>/psp/left/player_2/psp_status</topic>
            <topic>/psp/left/player_3/psp_status</topic>
            <topic>/psp/left/player_4/psp_status</topic>
            <topic>/psp/left/player_5/psp_status</topic>
            <topic>/psp/left/player_6/psp_status</topic>
            <topic>/psp/left/player_7/psp_status</topic>
            <topic>/psp/left/player_8/psp_status</topic>
            <topic>/psp/left/player_9/psp_status</topic>
            <topic>/psp/left/player_10/psp_status</topic>
            <topic>/psp/left/player_11/psp_status</topic>
          </topics>
        </profile>
      </profiles>
    </enclave>
  </enclaves>
</policy>
