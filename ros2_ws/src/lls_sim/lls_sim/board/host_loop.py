"""The standalone closed loop (lls_sim.mujoco_model.runner.ClosedLoop) driving the board over serial.

:class:`SerialRobot` gives a :class:`SerialBackend` the small interface
ClosedLoop expects of RobotSim (sensors, apply_impedance, step, time), so the
same controllers run in one process against the board or its emulator: a
hardware-in-the-loop check of the link and the firmware without the ROS
graph's latency, and the benchmark's light host.
"""
from __future__ import annotations

import time

from lls_control.gait_table import GaitTable
from lls_sim.mujoco_model.robot_params import RobotDesign
from lls_sim.mujoco_model.runner import ClosedLoop


class SerialRobot:
    """RobotSim's control interface on top of a SerialBackend (step = wait for the next STATE)."""

    def __init__(self, backend, design: RobotDesign = RobotDesign()):
        self.backend = backend
        self.design = design

    def reset(self, seed=None, state=None) -> None:
        """The board's robot is where it is (the emulator starts on the gait's touch-down)."""

    def sensors(self):
        return self.backend.read()

    def apply_impedance(self, commands) -> None:
        self.backend.apply(list(commands))

    def step(self, n: int = 1) -> list:
        for _ in range(int(n)):
            self.backend.advance()
        return []

    @property
    def time(self) -> float:
        return self.backend.time


def run_closed_loop(backend, speed: float, duration: float) -> ClosedLoop:
    """Arm the board and run the controllers for ``duration`` wall seconds (or until disarmed)."""
    loop = ClosedLoop(SerialRobot(backend), GaitTable.default().lookup(speed))
    backend.arm()
    start = time.monotonic()
    while time.monotonic() - start < duration and backend.armed and backend.link_up:
        loop.tick()
    return loop
