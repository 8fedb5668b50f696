"""The leg geometry parameters of the nodes that run the leg odometry (leg_angle_planner, leg_odometry)."""
from __future__ import annotations

from lls_control.leg_odometry import LegGeometry
from lls_control.nodes.parameters import ParameterError, ParamSpec

GEOMETRY_PARAMETERS = (
    ParamSpec('rest_length', LegGeometry.rest_length, 'leg rest length l0 of eq. (1), for the odometry [m]',
              0.01, 1.0),
    ParamSpec('crank_length', LegGeometry.crank_length, 'crank length l_dev of eq. (1) [m]', 0.001, 0.1),
    ParamSpec('rod_length', LegGeometry.rod_length, 'connecting rod of the crank-slider [m]', 0.002, 0.5),
    ParamSpec('hip_fore_aft', LegGeometry.hip_fore_aft, 'hips ahead of the body origin, x [m] (REP-103)',
              -0.5, 0.5),
    ParamSpec('hip_lateral', LegGeometry.hip_lateral, 'hips beside the body origin, |y| [m] (REP-103)',
              0.0, 0.5),
)


def leg_geometry(p: dict) -> LegGeometry:
    """The LegGeometry of a node's declared parameters (ParameterError naming them if inconsistent)."""
    try:
        return LegGeometry(*(p[spec.name] for spec in GEOMETRY_PARAMETERS))
    except ValueError as exc:
        raise ParameterError(f'parameters rest_length, crank_length, rod_length: {exc}') from None
