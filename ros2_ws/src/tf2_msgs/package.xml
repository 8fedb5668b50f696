<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>tf2_msgs/msg/TFMessage, the message of /tf and /tf_static, as ros2/geometry2 (jazzy) defines it: for a ROS 2 from PyPI, which has no tf2_msgs. Only that message (not FrameGraph, LookupTransform, TF2Error). Where a system tf2_msgs exists (/opt/ros/jazzy) scripts/setup.sh does not build this package.</description>
  <maintainer email="lls-runner@example.com">LLS runner team</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <!-- The packages whose types the .msg files use (tests/test_package_deps.py). -->
  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
