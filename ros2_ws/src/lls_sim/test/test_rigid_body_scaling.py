"""Table I: the robot column from the cockroach column by geometric + Froude scaling."""
import pytest

from lls_sim.rigid_body.params import COCKROACH_TABLE_I, ROBOT_TABLE_I, LLSParams
from lls_sim.rigid_body.scaling import scale_factors, scale_params, scale_table_column


def _printed_digits_match(value, printed, last_digit):
    """value agrees with the printed number to within one unit of its last printed digit."""
    return abs(value - printed) <= last_digit


@pytest.mark.parametrize(
    "field,last_digit",
    [("mass", 0.1), ("inertia", 0.1e-3), ("leg_length", 0.001), ("stiffness", 10.0), ("stride_frequency", 0.01)],
)
def test_robot_column_from_cockroach_column(field, last_digit):
    scaled = scale_table_column(COCKROACH_TABLE_I, 1.5)
    assert _printed_digits_match(getattr(scaled, field), getattr(ROBOT_TABLE_I, field), last_digit)


def test_rounded_values():
    s = scale_table_column(COCKROACH_TABLE_I, 1.5)
    assert round(s.inertia, 4) == 0.0087
    assert round(s.stride_frequency, 2) == 3.44
    assert round(s.stiffness, -1) == 250.0
    # 0.1265 m: the paper prints 0.126 (truncated)
    assert int(s.leg_length * 1000) == 126


def test_scaling_is_a_group_and_dimensionless_groups_invariant():
    p = LLSParams()
    back = scale_params(scale_params(p, 0.0025), p.m)
    for f in ("m", "I", "k", "c", "l0", "l_dev", "d1", "d2"):
        assert getattr(back, f) == pytest.approx(getattr(p, f), rel=1e-12)
    q = scale_params(p, 0.0025)
    # relative stiffness k l0 / (m g) and I / (m l0^2) are invariant
    assert q.k * q.l0 / q.m == pytest.approx(p.k * p.l0 / p.m)
    assert q.I / (q.m * q.l0**2) == pytest.approx(p.I / (p.m * p.l0**2))
    f = scale_factors(1.0, 8.0)
    assert f.length == pytest.approx(2.0) and f.frequency == pytest.approx(2 ** -0.5)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_scale_rejects_bad_mass(bad):
    with pytest.raises(ValueError, match="m_to"):
        scale_factors(1.0, bad)
