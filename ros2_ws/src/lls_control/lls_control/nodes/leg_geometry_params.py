"""The leg geometry of the nodes that run the leg odometry (leg_angle_planner, leg_odometry).

The geometry is the robot's (lls_description): no node declares a length of its own. ``robot``
names another design file, ``climbing_design`` takes its climbing variant (run_stack.sh --climb).
"""
from __future__ import annotations

from lls_control.nodes.parameters import ParameterError, ParamSpec
from lls_description.leg_geometry import LegGeometry

GEOMETRY_PARAMETERS = (
    ParamSpec('robot', '', "robot design YAML the leg geometry is read from ('': the robot's own, "
              "lls_description's robot.yaml)"),
    ParamSpec('climbing_design', False, "the design's climbing variant (30 mm crank, 100 mm rod; "
              'docs/slopes.md)'),
)


def leg_geometry(p: dict) -> LegGeometry:
    """The LegGeometry of a node's robot parameters (ParameterError naming them if the file will not do)."""
    try:
        return LegGeometry.of_robot(p['robot'], 'climbing' if p['climbing_design'] else None)
    except (OSError, KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"parameters robot = {p['robot']!r}, climbing_design = {p['climbing_design']}: "
                             f"{exc}") from None
