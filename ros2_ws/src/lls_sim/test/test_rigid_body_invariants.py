"""Invariants: conservation laws in stance, mirror symmetry, trivial eigenvalues, an independent integrator."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lls_sim.rigid_body.params import LLSParams, cockroach_conservative
from lls_sim.rigid_body.periodic_gait import find_conservative_gait, find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap
from lls_sim.rigid_body.stability import nontrivial_eigenvalues, stance_jacobian, step_jacobian

CONSERVATIVE = LLSParams(c=0.0, l_dev=0.0)


def _hip_and_leg(rm, states, foot):
    h = rm.hip_body("left")
    th = states[:, 2]
    r = np.stack([np.cos(th) * h[0] - np.sin(th) * h[1], np.sin(th) * h[0] + np.cos(th) * h[1]], axis=1)
    hip = states[:, :2] + r
    return hip, hip - foot


def test_energy_and_angular_momentum_about_foot_conserved():
    rm = ReturnMap(CONSERVATIVE)
    traj = rm.stance_trajectory(1.0, 0.2, 0.05, -1.0, 1.0, 0.0)
    s = traj.states
    p = rm.params
    _, leg = _hip_and_leg(rm, s, traj.foot)
    L = np.linalg.norm(leg, axis=1)
    energy = 0.5 * p.m * (s[:, 3] ** 2 + s[:, 4] ** 2) + 0.5 * p.I * s[:, 5] ** 2 + 0.5 * p.k * (L - p.l0) ** 2
    rel = s[:, :2] - traj.foot  # COM relative to the foot
    H = p.m * (rel[:, 0] * s[:, 4] - rel[:, 1] * s[:, 3]) + p.I * s[:, 5]
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-9
    assert np.max(np.abs(H - H[0])) / abs(H[0]) < 1e-9


def test_mirror_symmetry_right_stance_is_mirror_of_left():
    rm = ReturnMap()
    z = (1.0, 0.15, -0.02, -0.9)
    left = rm.stance_trajectory(*z, 1.04, 23.0, "left")
    right = rm.stance_trajectory(z[0], -z[1], -z[2], -z[3], 1.04, 23.0, "right")
    assert right.t[-1] == pytest.approx(left.t[-1], abs=1e-12)
    mirror = np.array([-1, 1, -1, -1, 1, -1])
    assert np.allclose(right.states, left.states * mirror, atol=1e-12)
    assert right.lift_off.beta_lo == pytest.approx(left.lift_off.beta_lo, abs=1e-12)


def test_conservative_step_map_trivial_eigenvalues():
    rm = ReturnMap(cockroach_conservative())
    # continue from the COP at the COM (a symmetric gait, found by a delta scan) to the paper's COP
    g = None
    ds = np.linspace(0.0, 0.6, 25)
    r0 = ReturnMap(cockroach_conservative(0.0, 0.0))
    res = [r0.lift_off(0.35, d, 0, 0, 1.0, 0).mirrored[1] - d for d in ds]
    i = next(k for k in range(len(ds) - 1) if res[k] * res[k + 1] < 0)
    x = (ds[i], 0.0, 0.0)
    for s in np.linspace(0, 1, 6):
        g = find_conservative_gait(ReturnMap(cockroach_conservative(0.0075 * s, -0.005 * s)), 1.0, 0.35, guess=x)
        x = (g.delta, g.theta, g.theta_dot)
    J = step_jacobian(stance_jacobian(rm, g), None)[:4, :4]
    lam = np.linalg.eigvals(J)
    assert np.min(np.abs(lam + 1.0)) < 1e-6  # rotation: theta -> -theta under the mirror
    assert np.min(np.abs(lam - 1.0)) < 1e-5  # energy: the family of gaits of other speeds
    e = np.zeros(4)
    e[2] = 1.0
    assert np.allclose(J @ e, -e, atol=1e-6)


def test_symmetric_cop_gait_is_symmetric():
    """COP at the COM: no moment, theta_dot = 0, and a symmetric gait has beta_LO = beta_TD (analytic)."""
    rm = ReturnMap(cockroach_conservative(0.0, 0.0))
    ds = np.linspace(0.0, 0.6, 25)
    res = [rm.lift_off(0.35, d, 0, 0, 1.0, 0).mirrored[1] - d for d in ds]
    i = next(k for k in range(len(ds) - 1) if res[k] * res[k + 1] < 0)
    g = find_conservative_gait(rm, 1.0, 0.35, guess=(ds[i], 0.0, 0.0))
    assert g.beta_lo == pytest.approx(1.0, abs=1e-9)
    assert abs(g.theta_dot) < 1e-9


def test_rotation_eigenvalue_of_controlled_map():
    rm = ReturnMap()
    g = find_periodic_gait(rm, 1.04, 0.16)
    eig = nontrivial_eigenvalues(step_jacobian(stance_jacobian(rm, g), None))
    assert eig.rotation_check < 1e-6


def test_jacobian_step_study():
    rm = ReturnMap()
    g = find_periodic_gait(rm, 1.04, 0.16)
    D1 = stance_jacobian(rm, g, rel_step=1e-4)
    D2 = stance_jacobian(rm, g, rel_step=1e-6)
    assert np.allclose(D1, D2, atol=1e-5)


def _independent_stance(p: LLSParams, v, delta_body, theta, theta_dot, beta, omega):
    """The same left stance written independently (polar leg vector, scipy DOP853, terminal event)."""
    hip_b = np.array([-abs(p.d1), p.d2])

    def rot(th):
        return np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])

    l_td = p.l0 - p.l_dev * math.sin(0.0)
    leg_angle = theta + beta  # CCW from +y of the hip->foot vector
    foot = rot(theta) @ hip_b + l_td * np.array([-math.sin(leg_angle), math.cos(leg_angle)])
    head = theta + delta_body
    y0 = [0.0, 0.0, theta, -v * math.sin(head), v * math.cos(head), theta_dot]

    def geom(t, y):
        r = rot(y[2]) @ hip_b
        leg = np.array(y[:2]) + r - foot
        L = math.hypot(*leg)
        u = leg / L
        rdot = y[5] * np.array([-r[1], r[0]])
        Ld = float(u @ (np.array(y[3:5]) + rdot))
        lt = p.l0 - p.l_dev * math.sin(omega * t)
        return r, u, L, Ld, lt

    def rhs(t, y):
        r, u, L, Ld, lt = geom(t, y)
        f = p.k * (lt - L) - p.c * Ld
        F = f * u
        return [y[3], y[4], y[5], F[0] / p.m, F[1] / p.m, (r[0] * F[1] - r[1] * F[0]) / p.I]

    def ev(t, y):
        _, _, L, _, lt = geom(t, y)
        return lt - L if t > 1e-6 else 1.0

    ev.terminal = True
    ev.direction = -1
    sol = solve_ivp(rhs, (0, 1.0), y0, method="DOP853", rtol=1e-11, atol=1e-13, events=ev)
    return sol.t_events[0][0], sol.y_events[0][0]


def test_against_independent_scipy_stance():
    p = LLSParams()
    rm = ReturnMap(p)
    args = (1.02, 0.16, -0.02, -0.9, 1.04, 23.4)
    t_ref, y_ref = _independent_stance(p, *args)
    lo = rm.lift_off(*args)
    assert lo.duration == pytest.approx(t_ref, abs=1e-9)
    vx, vy = y_ref[3], y_ref[4]
    assert lo.v == pytest.approx(math.hypot(vx, vy), abs=1e-9)
    assert lo.theta == pytest.approx(y_ref[2], abs=1e-9)
    assert lo.theta_dot == pytest.approx(y_ref[5], abs=1e-8)


def test_assembled_jacobian_equals_finite_differences_of_controlled_step_map():
    """stability.step_jacobian (gains assembled analytically) vs central differences of ReturnMap.step."""
    from lls_control.leg_angle_law import LegAngleGains

    rm = ReturnMap()
    g = find_periodic_gait(rm, 1.04, 0.16)
    gains = LegAngleGains(0.7, 0.2)
    J = step_jacobian(stance_jacobian(rm, g), gains)
    Z = g.Z
    h = 1e-6
    Jfd = np.empty((5, 5))
    for j in range(5):
        dz = np.zeros(5)
        dz[j] = h
        Jfd[:, j] = (rm.step(Z + dz, g.omega, (g.beta_td, g.beta_lo), gains)
                     - rm.step(Z - dz, g.omega, (g.beta_td, g.beta_lo), gains)) / (2 * h)
    assert np.allclose(J, Jfd, atol=1e-6)
