<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lls_sim</name>
  <version>0.1.0</version>
  <description>Hardware/sim bridge of the LLS runner (MuJoCo distributed-mass model or the board's serial link) and the rigid-body LLS model with its gait and stability analysis.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code imports (tests/test_package_deps.py checks it):
       rosdep keys of rosdistro's rosdep/*.yaml and ROS package names.
       The tests also import `crc` (an independent CRC-32 reference), which
       has no rosdep key: requirements-python.txt pins it. The foxglove_bridge
       node's `foxglove` (pip foxglove-sdk) has none either: requirements-python.txt
       pins it too, and the node says what to install when it is missing. -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>lls_board</exec_depend>
  <exec_depend>lls_plant</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>lls_control</exec_depend>
  <exec_depend>lls_description</exec_depend>
  <exec_depend>lls_msgs_py</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>python-cobs-pip</exec_depend>
  <exec_depend>python3-imageio</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-mujoco-pip</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pil</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
