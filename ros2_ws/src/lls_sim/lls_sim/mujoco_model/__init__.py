"""Distributed-mass MuJoCo model of the LLS robot (issue 4); pure Python, no rclpy.

Modules: robot_params (the design, read from lls_description's robot.yaml; the motors are
lls_description.motors), crank_slider (closed-form kinematics), mjcf_builder (generated MJCF),
foot_pin (stance pinning and the release mechanism), sensors, robot_sim (RobotSim), gaits (the
gait of the running plane), mujoco_backend (RobotSim and the firmware's servo as the bridge's
backend) and simulated_board (the same in a process of its own, in real time), sim_loop (SimLoop:
that backend, the bridge core in lockstep and the host's GaitController, without ROS), runner (runs
SimLoop for a given time), run_outputs, metrics, plots (Figs. 8-10), video, and the sweeps. The command line is lls_sim.cli (``lls_sim_run``). See docs/mujoco_model.md.
"""
import os as _os

# Offscreen rendering needs a headless GL back end chosen before mujoco is imported;
# EGL (Mesa's software EGL here) works without a display.  An explicit setting wins.
_os.environ.setdefault("MUJOCO_GL", "egl")
