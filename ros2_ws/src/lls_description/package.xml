<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>lls_description</name>
  <version>0.1.0</version>
  <description>The LLS robot's one description: its design file (robot.yaml: body, legs, hips, casters, sensors, and the climbing variant), its motors (motors.yaml, the motor and gearhead model) and the leg geometry read from them. Pure Python, no rclpy, no MuJoCo: the board's CONFIG, the host's nodes, the MuJoCo robot, its URDF and the rigid-body model all take their dimensions from here.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>Apache-2.0</license>

  <!-- Exactly what the code imports (tests/test_package_deps.py checks it). -->
  <buildtool_depend>python3-setuptools</buildtool_depend>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
