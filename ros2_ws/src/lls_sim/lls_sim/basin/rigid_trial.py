"""The same perturbation through the rigid-body model's return map (lls_sim.rigid_body).

The rigid-body LLS runs the periodic gait the robot's planner would plan at the
commanded speed (the gait table at command x the speed loop's feed-forward, with
the robot's scheduled (c1, c2) and omega held: the model has no speed loop). The
impulse changes the touch-down state (v, delta, theta_dot) of a left stance: a
touch-down, where its return map starts, whatever the phase the robot was pushed
at. It has recovered if the controlled step map (eqs. 2-4) runs ``steps``
stances without a stance failure and ends within ``tolerance`` of the gait's
speed (and within 0.05 rad of its heading delta); theta is left free, as the LLS's
heading is neutral.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lls_control.conventions import heading_from_velocity, velocity_from_heading
from lls_control.gait_planner import initial_gait
from lls_control.gait_table import GaitTable
from lls_control.leg_angle_planner import GainSchedule
from lls_control.speed_regulator import SpeedLoopParams

from ..mujoco_model.robot_params import RobotDesign
from ..rigid_body.return_map import ReturnMap, StanceFailure
from .perturbation import Perturbation


@dataclass(frozen=True)
class RigidTrialSpec:
    speed: float
    perturbation: Perturbation
    steps: int = 40
    tolerance: float = 0.05


def perturbed_state(z: np.ndarray, p: Perturbation, mass: float, inertia: float) -> np.ndarray:
    """Touch-down state (v, delta, theta, theta_dot, beta) after the impulse of ``p`` (paper frame W)."""
    v, delta, theta, theta_dot, beta = (float(x) for x in z)
    if p.kind == "yaw":
        return np.array([v, delta, theta, theta_dot + p.size / inertia, beta])
    if p.kind == "speed":
        return np.array([v + p.size / mass, delta, theta, theta_dot, beta])
    vx, vy = velocity_from_heading(v, delta, theta)
    left = (-math.cos(theta), -math.sin(theta))          # the body's left axis in W (x right, y forward)
    v2, delta2 = heading_from_velocity(vx + p.size / mass * left[0], vy + p.size / mass * left[1], theta)
    return np.array([v2, delta2, theta, theta_dot, beta])


def rigid_trial(spec: RigidTrialSpec) -> bool:
    design = RobotDesign()
    gait = initial_gait(GaitTable.default(), spec.speed, SpeedLoopParams())
    gains = GainSchedule().at(spec.speed)
    rm = ReturnMap()                       # the Section IV-A model the gait table was built with
    z = perturbed_state(np.array([gait.speed, gait.delta, gait.theta, gait.theta_dot, gait.beta_des_td]),
                        spec.perturbation, design.total_mass, design.body.yaw_inertia)
    try:
        for _ in range(spec.steps):
            z = rm.step(z, gait.omega, (gait.beta_des_td, gait.beta_des_lo), gains)
            if not np.all(np.isfinite(z)) or not 0.0 < z[4] < math.pi / 2:
                return False
    except StanceFailure:
        return False
    return abs(z[0] / gait.speed - 1.0) < spec.tolerance and abs(z[1] - gait.delta) < 0.05
