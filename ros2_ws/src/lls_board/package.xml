<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lls_board</name>
  <version>0.1.0</version>
  <description>The motor board of the LLS runner: its firmware in C (the 1 kHz leg servo, plan validation, the serial protocol, the board's state machine), built for the host as a shared library and for the Cortex-M7; the thin Python binding the simulated board and the tests load it with; and the protocol's Python reference (protocol.py, framing.py), which the host's serial session speaks.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code uses (tests/test_package_deps.py checks it): CMake's
       find_package()s as buildtool dependencies, the Python imports by rosdep key. -->
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>ament_cmake_python</buildtool_depend>

  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>lls_control</exec_depend>
  <exec_depend>python-cobs-pip</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <!-- The servo-vector test also imports lls_sim (the vectors are recorded from its MuJoCo loop):
       lls_sim depends on lls_board, so it cannot be declared here (colcon would find a cycle); the
       repo's pytest runs it with both built. -->
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
