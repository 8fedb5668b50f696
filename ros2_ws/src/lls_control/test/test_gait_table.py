"""The speed -> gait table loader: interpolation, range errors, file format, shipped file."""
import math

import numpy as np
import pytest

from lls_control.gait_table import COLUMNS, GaitPoint, GaitTable, write_gait_csv


def _pt(speed, k):
    return GaitPoint(speed, 1.0 + k, 1.1 + k, 20 + k, 0.0, 0.14 + k, 0.1 + k, -0.02, -0.9 + k, 0.5)


def test_interpolation_midpoint(tmp_path):
    path = tmp_path / "t.csv"
    write_gait_csv(path, [_pt(1.0, 0.0), _pt(0.5, 0.1)])
    table = GaitTable.from_csv(path)
    assert table.speed_range == (0.5, 1.0)
    g = table.lookup(0.75)
    assert g.beta_des_td == pytest.approx(1.05)
    assert g.omega == pytest.approx(20.05)
    assert table.lookup(1.0).beta_des_td == pytest.approx(1.0)


def test_outside_range_names_speed_and_range(tmp_path):
    path = tmp_path / "t.csv"
    write_gait_csv(path, [_pt(0.5, 0.0), _pt(1.0, 0.1)])
    table = GaitTable.from_csv(path)
    with pytest.raises(ValueError, match=r"1\.5.*\[0\.5, 1\.0\]"):
        table.lookup(1.5)


def test_bad_files(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("speed,omega\n1,2\n")
    with pytest.raises(ValueError, match="header"):
        GaitTable.from_csv(p)
    p.write_text("")
    with pytest.raises(ValueError, match="empty"):
        GaitTable.from_csv(p)
    with pytest.raises(ValueError, match="empty"):
        GaitTable([])


def test_shipped_table_is_consistent():
    table = GaitTable.default()
    lo, hi = table.speed_range
    assert 0 < lo < hi
    for p in table.points:
        assert 0 < p.beta_des_td < math.pi / 2 and 0 < p.beta_des_lo < math.pi / 2
        assert p.omega > 0 and p.step_period > 0
    speeds = np.array([p.speed for p in table.points])
    assert np.all(np.diff(speeds) > 0)
    # the table covers the paper's Fig. 7 speed (1.025 m/s)
    assert lo <= 1.025 <= hi
    assert COLUMNS[0] == "speed"


def test_shipped_table_contains_paper_fig7_gait():
    """At the paper's Fig. 7 speed the table gives the paper's beta_des = 1.04 rad and its state."""
    g = GaitTable.default().lookup(1.025)
    assert g.beta_des_td == pytest.approx(1.04, abs=0.003)
    assert g.delta == pytest.approx(0.16, abs=0.01)
    assert g.theta == pytest.approx(-0.021, abs=0.01)
    assert g.theta_dot == pytest.approx(-0.907, abs=0.05)
    # eq. (4) with the table's angles gives Fig. 8's c3 = 0.84
    from lls_control.leg_angle_law import LegAngleGains, c3_coefficient

    assert round(c3_coefficient(LegAngleGains(), g.beta_des_td, g.beta_des_lo), 2) == 0.84


def test_speed_at_beta_inverts_the_tables_beta_des_and_theta_follows_it():
    table = GaitTable.default()
    for speed in (0.6, 1.0, 1.4):
        g = table.lookup(speed)
        assert table.speed_at_beta(g.beta_des_td) == pytest.approx(speed, abs=2e-3)
        assert table.theta_at_beta(g.beta_des_td) == pytest.approx(g.theta, abs=2e-4)
    with pytest.raises(ValueError, match="outside the gait table"):
        table.speed_at_beta(1.5)
