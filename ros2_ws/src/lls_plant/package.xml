<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lls_plant</name>
  <version>0.1.0</version>
  <description>The MuJoCo robot's 1 ms control period in C (drives, casters, the LLS stance switch, claws, encoders, gyro, around mj_step) and the standalone closed loop that runs it with the board firmware's servo and no Python per period; a thin ctypes binding for lls_sim.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>ament_cmake_python</buildtool_depend>

  <!-- CMake links the firmware and libmujoco (from the mujoco wheel). -->
  <depend>lls_board</depend>
  <depend>python3-mujoco-pip</depend>

  <exec_depend>ament_index_python</exec_depend>

  <!-- The tests also drive lls_sim's RobotSim and SimLoop, which depend on this package. -->
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
