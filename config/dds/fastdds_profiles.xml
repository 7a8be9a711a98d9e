<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profiles of the psp_ros lockstep topics: fast loss recovery.

  Loaded by every psp_ros process through FASTDDS_DEFAULT_PROFILES_FILE, which
  psp_ros/ros/transport.py sets to this file unless it is set already (docs/ros.md,
  "Lossy links"). rmw_fastrtps looks up a data_writer / data_reader profile named after
  the ROS topic when it creates a publisher / subscription, then applies the ROS QoS of
  the code (psp_ros/ros/qos.py: reliability, durability, history, depth) over it. These
  profiles set only what the ROS QoS has no word for, the reliability timing:

  - writers: heartbeat_period 20 ms (Fast DDS: 3 s). A reliable reader asks for a lost
    sample only when a heartbeat tells it what it missed, and it holds back every later
    sample of that writer until the gap is repaired, so a lost world state or command
    stalled the lockstep for up to 3 s. The periodic heartbeat runs only while some
    reader has not acknowledged a sample.
  - writers: nack_response_delay 0 (Fast DDS: 5 ms): resend at once when asked.
  - readers: heartbeat_response_delay 0 (Fast DDS: 5 ms): ask at once.

  test/ros/test_fastdds_profiles.py holds the topic list to psp_ros/ros/topics.py.
-->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <data_writer profile_name="/psp/world_state">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_1/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_2/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_3/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_4/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_5/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_6/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_7/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_8/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_9/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_10/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/left/player_11/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_writer profile_name="/psp/right/command">
      <times>
        <heartbeat_period><sec>0</sec><nanosec>20000000</nanosec></heartbeat_period>
        <nack_response_delay><sec>0</sec><nanosec>0</nanosec></nack_response_delay>
      </times>
    </data_writer>
    <data_reader profile_name="/psp/world_state">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_1/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_2/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_3/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_4/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_5/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_6/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_7/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_8/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_9/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_10/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/left/player_11/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
    <data_reader profile_name="/psp/right/command">
      <times>
        <heartbeat_response_delay><sec>0</sec><nanosec>0</nanosec></heartbeat_response_delay>
      </times>
    </data_reader>
  </profiles>
</dds>
