"""Sweeps and the table command: every gait they return is periodic when re-checked with the step map."""
import numpy as np

from lls_control.gait_table import GaitTable
from lls_control.leg_angle_law import LegAngleGains
from lls_sim.rigid_body import planning_reports
from lls_sim.rigid_body.gait_table_builder import TABLE_BETA_RANGE
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.sweeps import compute_gait_surface


def test_surface_gaits_are_periodic_and_parallel_equals_serial():
    betas, deltas = [1.0, 1.07, 1.14], [0.05, 0.16, 0.4]
    par = compute_gait_surface(betas, deltas, workers=2, progress=None)
    ser = compute_gait_surface(betas, deltas, workers=1, progress=None)
    assert np.array_equal(par.found, ser.found)
    assert np.allclose(par.gaits[par.found], ser.gaits[ser.found], atol=1e-12)
    rm = ReturnMap()
    for i, j in zip(*np.nonzero(par.found)):
        g = par.gait(i, j)
        Z1 = rm.step(g.Z, g.omega, (g.beta_td, g.beta_lo), LegAngleGains())
        assert np.allclose(Z1, g.Z, atol=1e-8)
    assert par.max_eigenvalues().shape == (3, 3)


def test_table_command_writes_a_loadable_table(tmp_path):
    path = tmp_path / "table.csv"
    report = planning_reports.table(beta_min=TABLE_BETA_RANGE[0], beta_max=TABLE_BETA_RANGE[1], n=5, incline=None,
                                    csv=str(path), heading=0.0)
    assert report.data["path"] == str(path) and len(report.data["points"]) == 5
    table = GaitTable.from_csv(path)
    lo, hi = table.speed_range
    assert len(table.points) == 5 and lo < hi
    rm = ReturnMap()
    for p in table.points:
        Z = np.array([p.speed, p.delta, p.theta, p.theta_dot, p.beta_des_td])
        assert np.allclose(rm.step(Z, p.omega, (p.beta_des_td, p.beta_des_lo), LegAngleGains()), Z, atol=1e-8)
