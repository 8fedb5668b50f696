"""Simulation and hardware side of the LLS runner (no rclpy here).

- :mod:`lls_sim.rigid_body`: the rigid-body LLS model, gait and stability analysis.
- :mod:`lls_sim.mujoco_model`: the distributed-mass MuJoCo model of the robot.
- :mod:`lls_sim.nodes`: the rclpy bridge node (the only place rclpy is imported).
"""
