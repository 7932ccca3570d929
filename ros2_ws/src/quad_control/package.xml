<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_control</name>
  <version>0.1.0</version>
  <description>Nominal and fault-tolerant quadcopter controllers for quadft.</description>
  <maintainer email="maintainers@quadft.invalid">quadft maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>quad_msgs_py</exec_depend>
  <exec_depend>quad_sim</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <!-- Python libraries, as rosdep keys (in this repository they come from PyPI, pinned in
       requirements/, and ./quad installs them). A flight only loads, re-verifies and flies
       the committed gain files (numpy and scipy). -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <!-- The solvers of `quad synth` (quad_control.synthesis builders; the pip extra
       quad_control[synthesis]) are optional: `QUADFT_SYNTHESIS=1 rosdep install ...` installs
       them. clarabel has no rosdep key (pip install clarabel, or requirements/). -->
  <exec_depend condition="$QUADFT_SYNTHESIS == 1">python3-cvxpy-pip</exec_depend>
  <exec_depend condition="$QUADFT_SYNTHESIS == 1">python-control-pip</exec_depend>
  <exec_depend condition="$QUADFT_SYNTHESIS == 1">python-slycot-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <!-- test/test_controller_node.py flies the detector node against the controller. -->
  <test_depend>quad_fdd</test_depend>
  <!-- The synthesis tests solve the designs' LMIs. -->
  <test_depend>python3-cvxpy-pip</test_depend>
  <test_depend>python-control-pip</test_depend>
  <test_depend>python-slycot-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
