<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>psp_ros</name>
  <version>0.1.0</version>
  <description>Policy Search Planning (Ma and Cameron, RoboCup 2008) for multi-agent cooperation on ROS 2: a 2D soccer referee, eleven learning player nodes and swappable opponents.</description>
  <maintainer email="psp-ros@example.org">psp_ros developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every key below resolves with rosdep: ROS packages by their name in the
       distribution (kilted/distribution.yaml), Python libraries by a key of rosdistro's
       rosdep/python.yaml. test/test_manifests.py checks this list against the imports
       of psp_ros/ and setup.py's install_requires. docs/install.md: installing. -->

  <!-- ROS 2 client library, interfaces and middleware -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>psp_ros_msgs</exec_depend>
  <!-- The nodes' transport settings and config/dds/fastdds_profiles.xml are Fast DDS's
       (psp_ros/ros/transport.py); it is Kilted's default RMW. -->
  <exec_depend>rmw_fastrtps_cpp</exec_depend>
  <!-- ros2 launch psp_ros match.launch.xml (launch/match.launch.xml) -->
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>launch_xml</exec_depend>

  <!-- Python libraries (rosdep/python.yaml keys) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <!-- No rosdep key exists for pymunk (the physics, psp_ros/sim/physics.py) nor for
       pettingzoo (psp_ros/envs, the PettingZoo environment): rosdistro has neither in
       rosdep/base.yaml or rosdep/python.yaml. Install them with pip (docs/install.md):
         python3 -m pip install "pymunk>=7,<8" "pettingzoo>=1.24" -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
