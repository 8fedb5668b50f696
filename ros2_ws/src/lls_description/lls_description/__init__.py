"""The LLS robot's one description: its design file and the leg geometry read from it.

:data:`robot_file.ROBOT_FILE` is the design (robot.yaml); :class:`leg_geometry.LegGeometry`
is the legs' kinematics every place that needs them takes from it. No rclpy, no MuJoCo.
"""
