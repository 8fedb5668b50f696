"""Which gait the MuJoCo robot runs: the gait table of its running plane, the gait at a speed, and the
controller's settings for that plane.

The gaits come from the rigid-body gait table (:class:`lls_control.gait_table.GaitTable`); if the table
file is not there, :data:`FIG7_GAIT` (the rigid-body model's periodic gait of the paper's Fig. 7,
computed with lls_sim.rigid_body) is used.
"""
from __future__ import annotations

import warnings
from typing import Optional

from lls_control.controller_config import ControllerConfig
from lls_control.gait_table import GaitPoint, GaitTable

from .robot_params import TerrainParams


#: Periodic gait of the rigid-body model at (beta_des^TD, delta) = (1.04, 0.16), Section IV-A
#: parameters: lls_sim.rigid_body.periodic_gait.find_periodic_gait(ReturnMap(), 1.04, 0.16).
#: It reproduces Fig. 7's (v, theta, theta_dot) = (1.025, -0.021, -0.907).
FIG7_GAIT = GaitPoint(speed=1.0254638425869753, beta_des_td=1.04, beta_des_lo=0.9972748121960215,
                      omega=23.372705382113082, phase_td=0.0, step_period=0.15923876903384096,
                      delta=0.16, theta=-0.020596656331235287, theta_dot=-0.9072028034762524,
                      max_eig=float("nan"))


def gait_table_for(terrain: TerrainParams, g: float) -> GaitTable:
    """The gait table of the running plane: the shipped (level) one, or the rigid-body model's family on
    that incline (lls_sim.rigid_body.gait_table_builder.incline_gait_points; ValueError where it has none).
    Across the fall line it is the level table: there the legs steer apart (:func:`controllers_for`), and
    at the gait's speed the stride's crank rate differs from the level one by 0.5 % at 2 deg (23.37 ->
    23.49 rad/s for the 1.025 m/s gait, lls_sim.rigid_body.traverse); the robot was measured on it up to
    3 deg (docs/slopes.md)."""
    if terrain.level or not terrain.plane(g).along_fall_line:
        return GaitTable.default()
    from lls_sim.rigid_body.gait_table_builder import incline_gait_points

    return GaitTable(incline_gait_points(terrain.plane(g)))


def controllers_for(terrain: TerrainParams, g: float, controllers: ControllerConfig, gait: GaitPoint
                    ) -> ControllerConfig:
    """``controllers`` for the running plane: across the fall line the heading hold gets the rigid-body
    traverse's steer for ``gait`` as its feed-forward and an integral
    (lls_sim.rigid_body.traverse.traverse_hold); elsewhere, with the hold off (gain 0) or with
    ``controllers.traverse_steer`` False, unchanged."""
    if terrain.level or not controllers.traverse_steer:
        return controllers
    from dataclasses import replace

    from lls_sim.rigid_body.traverse import traverse_hold

    heading = traverse_hold(terrain.plane(g), gait, controllers.heading)
    return controllers if heading is controllers.heading else replace(controllers, heading=heading)


def gait_for_speed(speed: float, table: Optional[GaitTable] = None) -> tuple[GaitPoint, str]:
    """(gait, source): ``table``'s (default: the shipped table's) gait at table speed ``speed``, else
    FIG7_GAIT with a warning."""
    try:
        table = table if table is not None else GaitTable.default()
    except (FileNotFoundError, OSError, ValueError) as exc:
        warnings.warn(f"gait table unavailable ({exc}); using the Fig. 7 rigid-body gait "
                      f"(v = {FIG7_GAIT.speed:.3f} m/s) instead of {speed} m/s", stacklevel=2)
        return FIG7_GAIT, "fig7-fallback"
    lo, hi = table.speed_range
    if not lo <= speed <= hi:
        warnings.warn(f"speed {speed} m/s is outside the gait table's [{lo:.3f}, {hi:.3f}] m/s; "
                      "using the nearest end", stacklevel=2)
    return table.lookup(min(max(speed, lo), hi)), "gait-table"
