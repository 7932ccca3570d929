<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_msgs_py</name>
  <version>0.1.0</version>
  <description>Shared message helpers for quadft: topic names, QoS profiles and conversions between numpy state and ROS 2 messages, plus rosbag I/O.</description>
  <maintainer email="maintainers@quadft.invalid">quadft maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- Every message package of the topic table (quad_msgs_py.topics). -->
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <!-- Python libraries, as rosdep keys (in this repository they come from PyPI, pinned in
       requirements/, and ./quad installs them). backports.zstd (Python < 3.14, quad_msgs_py.bag)
       has no rosdep key; rosbags pulls it in. -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- test/test_contract.py and test/test_transport.py also import quad_sim and quad_bringup,
       which depend on this package: as test_depend they would make a dependency cycle, which
       colcon refuses ("Unable to order packages topologically"). Build the workspace first. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
