"""The MuJoCo distributed-mass robot as a bridge backend.

The robot starts on the periodic gait of the gait table at the commanded
speed (a left touch-down), disarmed: while disarmed every joint gets zero
torque. One :meth:`MujocoBackend.advance` is one control period (several
physics substeps with the impedance law evaluated in each, in RobotSim).
"""
from __future__ import annotations

from typing import Iterable, Optional

from lls_control.gait_table import GaitTable
from lls_control.impedance import JointImpedance
from lls_sim.bridge.backend import Backend
from lls_sim.mujoco_model.robot_sim import InitialState, RobotSim


class MujocoBackend(Backend):
    """RobotSim behind the Backend interface."""

    simulated = True

    def __init__(self, speed: float, seed: int = 0, gait_table: Optional[GaitTable] = None,
                 sim: Optional[RobotSim] = None, control_period: Optional[float] = None):
        table = gait_table if gait_table is not None else GaitTable.default()
        self.gait = table.lookup(speed)
        self.sim = sim if sim is not None else RobotSim(seed=seed)
        base = self.sim.design.numerics.control_dt
        period = base if control_period is None else float(control_period)
        self.periods_per_tick = int(round(period / base))
        if self.periods_per_tick < 1 or abs(self.periods_per_tick * base - period) > 1e-9:
            raise ValueError(f'a control period of {period * 1e3:g} ms is not a whole number of the '
                             f"model's {base * 1e3:g} ms periods")
        self.sim.reset(seed, InitialState.from_gait(self.gait, stance='left'))
        self._armed = False
        self.sim.motors_enabled = False

    @property
    def time(self) -> float:
        return self.sim.time

    def read(self):
        return self.sim.sensors()

    def apply(self, commands: Iterable[JointImpedance], stamp: Optional[float] = None) -> None:
        if self._armed:
            self.sim.apply_impedance(commands, stamp)

    def zero_torque(self, joints=None) -> None:
        names = self.joint_names if joints is None else tuple(joints)
        self.sim.apply_impedance(JointImpedance.free(n) for n in names)

    def arm(self) -> None:
        self._armed = True
        self.sim.motors_enabled = True

    def disarm(self) -> None:
        self.zero_torque()
        self._armed = False
        self.sim.motors_enabled = False

    @property
    def armed(self) -> bool:
        return self._armed

    def advance(self) -> None:
        self.sim.step(self.periods_per_tick)

    def ground_truth(self):
        return self.sim.ground_truth()

    def applied_torque(self):
        """Joint torques [N m] the motors apply now (JointState effort)."""
        return self.sim.applied_torque

    def diagnostics(self) -> dict:
        return {'backend': 'mujoco', 'gait_speed': f'{self.gait.speed:.3f}',
                'sim_time': f'{self.sim.time:.3f}'}
