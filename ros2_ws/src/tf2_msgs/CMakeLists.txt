cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

# tf2_msgs/msg/TFMessage (ros2/geometry2, jazzy) for a ROS 2 from PyPI, which has no tf2_msgs:
# the message of /tf and /tf_static (lls_sim robot_state). With a system Jazzy
# (/opt/ros/jazzy/share/tf2_msgs) scripts/setup.sh skips this package and the system's is used.
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
