"""A compatible fallback for the ROS 2 ``ros2`` command line (see docs/ros2_cli.md).

Used only where the real ros2cli is not installed (the PyPI-wheels setup);
on a real Jazzy install ``scripts/env.sh`` leaves the real ``ros2`` in place.
Every verb module imports rclpy lazily, inside its functions, so that
``ros2 run`` and ``ros2 --help`` start fast.
"""
