"""The rigid-body LLS on an incline: level ground unchanged, energy and momentum balances, bad input."""
import math
import subprocess
import sys

import numpy as np
import pytest

from lls_control.gait_table import GaitTable
from lls_sim.rigid_body.incline import STANDARD_GRAVITY, Incline
from lls_sim.rigid_body.incline_gaits import continue_over_incline, incline_eigenvalues, stance_balance
from lls_sim.rigid_body.params import SECTION_IV_A, ModelConventions
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_control.leg_angle_law import LegAngleGains

DEGREES = (-2.0, 0.0, 1.5, 3.0)


@pytest.fixture(scope="module")
def branch():
    alphas = np.radians(np.arange(-2.0, 3.01, 0.25))
    rows = continue_over_incline(alphas)
    return {round(math.degrees(r.incline.alpha), 6): r for r in rows if r is not None}


def test_level_incline_reproduces_the_level_gait_to_the_digit():
    level = find_periodic_gait(ReturnMap(), 1.04, 0.16)
    tilted = find_periodic_gait(ReturnMap(incline=Incline.uphill(0.0)), 1.04, 0.16)
    assert tilted == level
    # and the gait table shipped to the controllers (built before gravity was in the model)
    row = [p for p in GaitTable.default().points if abs(p.beta_des_td - 1.04) < 1e-9][0]
    assert level.v == pytest.approx(row.speed, abs=1e-9)
    assert level.omega == pytest.approx(row.omega, abs=1e-7)


@pytest.mark.parametrize("deg", DEGREES)
def test_energy_balance_closes_over_a_stance(branch, deg):
    """crank work = damper loss + work against gravity on a periodic gait (scipy DOP853, rtol 1e-12)."""
    b = branch[deg].balance
    assert abs(b.mechanical_change) < 1e-9
    assert abs(b.residual) < 1e-9 * max(1.0, abs(b.crank_work))


@pytest.mark.parametrize("deg", DEGREES)
def test_gravity_work_is_weight_times_height_gained(branch, deg):
    """Independent of the work integrals: m g sin(alpha) times the forward travel of the recorded stance."""
    r = branch[deg]
    g = r.gait
    traj = ReturnMap(incline=r.incline).stance_trajectory(g.v, g.delta, g.theta, g.theta_dot, g.beta_td, g.omega)
    climb = traj.states[-1, 1] - traj.states[0, 1]
    expected = SECTION_IV_A.m * STANDARD_GRAVITY * math.sin(r.incline.alpha) * climb
    assert r.balance.gravity_work == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("deg", DEGREES)
def test_fore_aft_impulse_balances_the_weight(branch, deg):
    """The mirrored gait repeats vy, so the leg's fore-aft impulse is m g sin(alpha) T (momentum)."""
    r = branch[deg]
    expected = SECTION_IV_A.m * STANDARD_GRAVITY * math.sin(r.incline.alpha) * r.gait.step_period
    assert r.balance.fore_aft_impulse == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize("deg", DEGREES)
def test_lateral_impulse_is_the_lateral_momentum_change(branch, deg):
    """Across the fall line gravity does nothing: the lateral impulse is m (vx_LO - vx_TD) = -2 m vx_TD."""
    r = branch[deg]
    g = r.gait
    heading = g.delta + g.theta                      # body-relative delta (adopted)
    vx_td = -g.v * math.sin(heading)
    assert r.balance.lateral_impulse == pytest.approx(-2.0 * SECTION_IV_A.m * vx_td, abs=1e-8)


def test_uphill_takes_crank_work_and_downhill_gives_it_back(branch):
    crank = [branch[d].balance.crank_work for d in (-2.0, 0.0, 3.0)]
    damper = [branch[d].balance.damper_loss for d in (-2.0, 0.0, 3.0)]
    assert crank[0] < 0.0 < crank[1] < crank[2]              # downhill the crank brakes
    assert crank[1] == pytest.approx(damper[1], rel=1e-9)    # level: the crank only covers the damper


def test_uphill_gait_is_not_periodic_without_gravity(branch):
    g = branch[3.0].gait
    lo = ReturnMap().lift_off(g.v, g.delta, g.theta, g.theta_dot, g.beta_td, g.omega)
    assert np.linalg.norm(lo.mirrored - g.state) > 1e-3
    lo = ReturnMap(incline=Incline.uphill(math.radians(3.0))).lift_off(
        g.v, g.delta, g.theta, g.theta_dot, g.beta_td, g.omega)
    assert np.linalg.norm(lo.mirrored - g.state) < 1e-9


def test_level_heading_eigenvalue_is_the_rotation_symmetry():
    rm = ReturnMap()
    lam, heading = incline_eigenvalues(rm, find_periodic_gait(rm, 1.04, 0.16), LegAngleGains())
    assert heading == pytest.approx(-1.0, abs=1e-6)
    assert len(lam) == 5


def test_damper_across_the_spring_balances_too():
    rm = ReturnMap(conventions=ModelConventions(damper_on="spring"), incline=Incline.uphill(math.radians(1.0)))
    g = find_periodic_gait(rm, 1.04, 0.16)
    b = stance_balance(rm, g)
    assert b.gravity_work > 0.0
    assert abs(b.residual) < 1e-9


@pytest.mark.parametrize("kwargs, name", [
    ({"alpha": math.radians(91.0)}, "Incline.alpha"),
    ({"alpha": float("nan")}, "Incline.alpha"),
    ({"heading": float("inf")}, "Incline.heading"),
    ({"g": 0.0}, "Incline.g"),
    ({"alpha": "steep"}, "Incline.alpha"),
])
def test_bad_incline_is_refused_with_its_name(kwargs, name):
    with pytest.raises(ValueError, match=name):
        Incline(**kwargs)


def test_return_map_refuses_a_traverse():
    with pytest.raises(ValueError, match="fall line"):
        ReturnMap(incline=Incline(alpha=0.1, heading=math.pi / 2))
    ReturnMap(incline=Incline(alpha=0.1, heading=math.pi))       # downhill is fine


def test_cli_refuses_an_incline_beyond_90_degrees():
    proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "incline", "--max-deg", "95"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--max-deg" in lines[0] and "[-90, 90] deg" in lines[0]


def test_cli_writes_the_incline_figure(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lls_sim.rigid_body", "incline", "--min-deg", "-1", "--max-deg", "1",
                           "--step-deg", "0.5", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "incline_gaits.png").stat().st_size > 10_000
    assert "+1.00" in proc.stdout and "-1.00" in proc.stdout


CLAW = ModelConventions(liftoff_on="claw")


def test_clawed_foot_released_at_the_spring_legs_lift_off_angle_is_the_spring_gait():
    spring = find_periodic_gait(ReturnMap(), 1.04, 0.16)
    claw = find_periodic_gait(ReturnMap(conventions=CLAW, release_angle=spring.beta_lo), 1.04, 0.16,
                              guess=(spring.v, spring.theta, spring.theta_dot, spring.omega))
    assert claw.v == pytest.approx(spring.v, abs=1e-9)
    assert claw.omega == pytest.approx(spring.omega, abs=1e-7)
    assert claw.step_period == pytest.approx(spring.step_period, abs=1e-9)


def test_clawed_foot_lets_go_at_its_release_angle_and_holds_tension_before():
    rm = ReturnMap(conventions=CLAW, release_angle=0.9, incline=Incline.uphill(math.radians(1.0)))
    g = find_periodic_gait(rm, 1.04, 0.16)
    assert g.beta_lo == pytest.approx(0.9, abs=1e-9)
    b = stance_balance(rm, g)
    assert b.min_force < -1.0                        # it pulled
    # the kinetic energy repeats; what is left at lift-off is the stretched spring's energy, which the
    # release throws away: the crank pays for it too
    assert b.mechanical_change > 1e-3
    assert abs(b.residual) < 1e-9


def test_a_release_angle_goes_with_a_clawed_foot_only():
    with pytest.raises(ValueError, match="release_angle"):
        ReturnMap(conventions=CLAW)
    with pytest.raises(ValueError, match="release_angle"):
        ReturnMap(release_angle=0.9)
