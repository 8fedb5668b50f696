cmake_minimum_required(VERSION 3.8)
project(lls_msgs_py)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GaitEvent.msg"
  "msg/FootContact.msg"
  "msg/StancePlan.msg"
  "msg/SwingPlan.msg"
  "msg/TouchdownTarget.msg"
  "msg/ImpedanceCommand.msg"
  "msg/LegForces.msg"
  "msg/GroundTruthTrack.msg"
  DEPENDENCIES std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
