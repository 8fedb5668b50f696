"""Stance-phase integration of the rigid-body LLS model (numba-compiled).

State during stance, in the paper frame W of lls_control.conventions:
``s = (x, y, theta, vx, vy, theta_dot)`` of the COM and body, with the foot
pinned at ``(fx, fy)``.  The hip (COP) is at ``r_P = (x, y) + R(theta) h``
with ``h`` its body coordinates.  The leg is the foot->hip vector of length
``L`` and unit ``u``; the leg force on the body is ``f u`` with the
compressive force (positive = pushing the body away from the foot)

    f = k (l(t) - L) - c * rate,   rate = L' - l'(t)  (damper across the spring)
                                     or   L'          (damper on the total length)

and l(t) from eq. (1) (lls_control.crank_trajectory, compiled here).  The
equations of motion are ``m (vx, vy)' = f u`` and
``I theta'' = (R(theta) h) x (f u)``.

Stance ends (lift-off) at the first zero crossing of the total force ``f``
(or of the spring force ``k (l - L)``).  Integration is classical RK4 on a
fixed grid; the lift-off step is found by sign change and refined by an
Illinois (regula falsi) root search on the length of a single RK4 step from
the last grid point, so the event time is exact to ~1e-15 s of the
integrator's own solution (no overshoot).  The map is smooth in the initial
state, which makes finite-difference Jacobians reliable.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from lls_control.crank_trajectory import rest_length_rate_value, rest_length_value

_rest_length = numba.njit(cache=True)(rest_length_value)
_rest_length_rate = numba.njit(cache=True)(rest_length_rate_value)

# indices into the parameter vector P passed to the kernels
P_M, P_I, P_K, P_C, P_L0, P_LDEV, P_OMEGA, P_PHASE, P_HX, P_HY, P_FX, P_FY, P_DAMPER, P_LIFTOFF = range(14)
N_PARAMS = 14
DAMPER_SPRING, DAMPER_TOTAL = 0.0, 1.0
LIFTOFF_TOTAL, LIFTOFF_SPRING = 0.0, 1.0


@numba.njit(cache=True)
def leg_kinematics(t, s, P):
    """Return (ux, uy, L, Ldot, l, ldot, rx, ry): leg unit/length/rate, rest length/rate, hip lever arm."""
    c = math.cos(s[2])
    sn = math.sin(s[2])
    rx = c * P[P_HX] - sn * P[P_HY]
    ry = sn * P[P_HX] + c * P[P_HY]
    px = s[0] + rx - P[P_FX]
    py = s[1] + ry - P[P_FY]
    L = math.sqrt(px * px + py * py)
    ux = px / L
    uy = py / L
    # hip velocity = COM velocity + theta_dot * z x r
    vpx = s[3] - s[5] * ry
    vpy = s[4] + s[5] * rx
    Ldot = ux * vpx + uy * vpy
    l = _rest_length(t, P[P_L0], P[P_LDEV], P[P_OMEGA], P[P_PHASE])
    ldot = _rest_length_rate(t, P[P_L0], P[P_LDEV], P[P_OMEGA], P[P_PHASE])
    return ux, uy, L, Ldot, l, ldot, rx, ry


@numba.njit(cache=True)
def leg_forces(t, s, P):
    """Return (f_total, f_spring, ux, uy, rx, ry) with compressive force positive."""
    ux, uy, L, Ldot, l, ldot, rx, ry = leg_kinematics(t, s, P)
    f_spring = P[P_K] * (l - L)
    if P[P_DAMPER] == DAMPER_SPRING:
        rate = Ldot - ldot
    else:
        rate = Ldot
    f = f_spring - P[P_C] * rate
    return f, f_spring, ux, uy, rx, ry


@numba.njit(cache=True)
def stance_rhs(t, s, P, out):
    """Equations of motion of the stance phase; writes ds/dt into ``out``."""
    f, fs, ux, uy, rx, ry = leg_forces(t, s, P)
    out[0] = s[3]
    out[1] = s[4]
    out[2] = s[5]
    out[3] = f * ux / P[P_M]
    out[4] = f * uy / P[P_M]
    out[5] = (rx * f * uy - ry * f * ux) / P[P_I]


@numba.njit(cache=True)
def liftoff_function(t, s, P):
    """Event function: total (or spring) leg force; stance ends where it crosses zero downwards."""
    f, fs, ux, uy, rx, ry = leg_forces(t, s, P)
    if P[P_LIFTOFF] == LIFTOFF_SPRING:
        return fs
    return f


@numba.njit(cache=True)
def rk4_step(t, s, h, P, out, k1, k2, k3, k4, tmp):
    stance_rhs(t, s, P, k1)
    for i in range(6):
        tmp[i] = s[i] + 0.5 * h * k1[i]
    stance_rhs(t + 0.5 * h, tmp, P, k2)
    for i in range(6):
        tmp[i] = s[i] + 0.5 * h * k2[i]
    stance_rhs(t + 0.5 * h, tmp, P, k3)
    for i in range(6):
        tmp[i] = s[i] + h * k3[i]
    stance_rhs(t + h, tmp, P, k4)
    for i in range(6):
        out[i] = s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@numba.njit(cache=True)
def integrate_stance(s0, P, h, t_max, out, record):
    """Integrate one stance from ``s0`` until lift-off.

    Writes the lift-off state into ``out`` and returns the stance duration,
    or -1.0 if the leg force is not positive right after touch-down, or
    -2.0 if no lift-off happens before ``t_max``.  If ``record`` has rows,
    the grid states (t, s0..s5) are stored there, the lift-off state last,
    and the unused rows get t = nan.
    """
    s = s0.copy()
    nxt = np.empty(6)
    k1 = np.empty(6)
    k2 = np.empty(6)
    k3 = np.empty(6)
    k4 = np.empty(6)
    tmp = np.empty(6)
    t = 0.0
    g_prev = liftoff_function(t, s, P)
    n_rec = record.shape[0]
    if n_rec > 0:
        record[0, 0] = t
        for i in range(6):
            record[0, i + 1] = s[i]
    step = 0
    while t < t_max:
        rk4_step(t, s, h, P, nxt, k1, k2, k3, k4, tmp)
        g = liftoff_function(t + h, nxt, P)
        step += 1
        if step == 1 and g <= 0.0:
            # the leg must load up after touch-down (g(0) = 0 exactly for spring-force lift-off)
            return -1.0
        if g <= 0.0 and g_prev > 0.0:
            # Illinois root search on the length of the last step
            a, ga = 0.0, g_prev
            b, gb = h, g
            side = 0
            for _ in range(100):
                dt = (a * gb - b * ga) / (gb - ga)
                rk4_step(t, s, dt, P, nxt, k1, k2, k3, k4, tmp)
                gd = liftoff_function(t + dt, nxt, P)
                if gd > 0.0:
                    a, ga = dt, gd
                    if side == -1:
                        gb *= 0.5
                    side = -1
                else:
                    b, gb = dt, gd
                    if side == 1:
                        ga *= 0.5
                    side = 1
                if b - a < 1e-15 or gd == 0.0:
                    break
            rk4_step(t, s, b, P, out, k1, k2, k3, k4, tmp)
            if n_rec > step:
                record[step, 0] = t + b
                for i in range(6):
                    record[step, i + 1] = out[i]
                record[step + 1 :, 0] = np.nan
            return t + b
        for i in range(6):
            s[i] = nxt[i]
        t += h
        g_prev = g
        if n_rec > step:
            record[step, 0] = t
            for i in range(6):
                record[step, i + 1] = s[i]
    return -2.0


_NO_RECORD = np.empty((0, 7))


def integrate(s0: np.ndarray, P: np.ndarray, h: float, t_max: float) -> tuple[np.ndarray, float]:
    """Lift-off state and stance duration (negative duration = failure, see integrate_stance)."""
    out = np.full(6, np.nan)
    t = integrate_stance(np.ascontiguousarray(s0, dtype=float), P, h, t_max, out, _NO_RECORD)
    return out, t


def integrate_recorded(s0: np.ndarray, P: np.ndarray, h: float, t_max: float) -> tuple[np.ndarray, float, np.ndarray]:
    """As :func:`integrate`, plus the trajectory on the grid (rows t, x, y, theta, vx, vy, theta_dot)."""
    n = int(math.ceil(t_max / h)) + 2
    rec = np.full((n, 7), np.nan)
    out = np.full(6, np.nan)
    t = integrate_stance(np.ascontiguousarray(s0, dtype=float), P, h, t_max, out, rec)
    rec = rec[np.isfinite(rec[:, 0])]
    return out, t, rec


def forces_along(rec: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Leg force on the body (Fx, Fy) and compressive magnitude f along a recorded trajectory."""
    res = np.empty((rec.shape[0], 3))
    for i in range(rec.shape[0]):
        f, fs, ux, uy, rx, ry = leg_forces(rec[i, 0], rec[i, 1:], P)
        res[i] = (f * ux, f * uy, f)
    return res
