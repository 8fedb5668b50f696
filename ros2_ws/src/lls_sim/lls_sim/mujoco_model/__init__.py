"""Distributed-mass MuJoCo model of the LLS robot (issue 4); pure Python, no rclpy.

Modules: robot_params (the design, read from lls_description's robot.yaml; the motors are
lls_description.motors), crank_slider (closed-form kinematics), mjcf_builder (generated MJCF),
foot_pin (stance pinning and the release mechanism), sensors, robot_sim (RobotSim, what the sim
bridge wraps), runner (the standalone closed loop), run_outputs, metrics, plots (Figs. 8-10),
video, and the sweeps. The command line is lls_sim.cli (``lls_sim_run``). See docs/mujoco_model.md.
"""
import os as _os

# Offscreen rendering needs a headless GL back end chosen before mujoco is imported;
# EGL (Mesa's software EGL here) works without a display.  An explicit setting wins.
_os.environ.setdefault("MUJOCO_GL", "egl")
