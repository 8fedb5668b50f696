<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lls_control</name>
  <version>0.1.0</version>
  <description>Controllers of the LLS runner: stance-phase crank control (eq. 1), the stride-level leg-angle planner (eqs. 2-4), foot-contact event detection and swing (hip PD) control.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code imports (tests/test_package_deps.py checks it):
       rosdep keys of rosdistro's rosdep/*.yaml and ROS package names. -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>lls_description</exec_depend>
  <exec_depend>lls_msgs_py</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
