<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>Scenario bring-up, the quad command-line interface, bag recording, plots and reports for quadft.</description>
  <maintainer email="maintainers@quadft.invalid">quadft maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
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
  <!-- Python libraries, as rosdep keys (in this repository they come from PyPI, pinned in
       requirements/, and ./quad installs them). Without a rosdep key, from PyPI only:
       mcap and zstandard (bags), dask and distributed (campaigns), pyarrow (campaign table),
       and, optional, foxglove-sdk (the live view of quad run with its foxglove option; the pip extra quad_bringup[live]). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- An independent decoder of the recorder's bags (test/test_recorder.py). -->
  <test_depend>mcap-ros2-support</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
