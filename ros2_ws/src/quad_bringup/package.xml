<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>Scenario bring-up, the quad command-line interface, bag recording, plots and reports for quadft.</description>
  <maintainer email="maintainers@quadft.invalid">quadft maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>quad_msgs_py</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>quad_fdd</exec_depend>
  <exec_depend>quad_control</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <!-- Python libraries. In this repository they are installed from PyPI
       (requirements/ + ./quad); the keys below are for rosdep users. -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
