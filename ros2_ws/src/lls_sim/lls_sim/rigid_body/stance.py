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
equations of motion are ``m (vx, vy)' = f u + m g_plane`` and
``I theta'' = (R(theta) h) x (f u)``, where ``g_plane = (gx, gy)`` is the
part of gravity in the running plane (zero on level ground; on an incline
:mod:`.incline`). Gravity acts at the COM, so it adds no moment.

Stance ends (lift-off) at the first zero crossing of the total force ``f``
(or of the spring force ``k (l - L)``).  Integration is explicit Runge-Kutta on a
fixed grid; the lift-off step is found by sign change and refined by an
Illinois (regula falsi) root search on the length of a single RK4 step from
the last grid point, so the event time is exact to ~1e-15 s of the
integrator's own solution (no overshoot).  The Runge-Kutta tableau is a
parameter: the classical RK4, or the 8th-order Dormand-Prince propagator
(the one inside scipy's DOP853) used with a fixed step (the default of
ReturnMap, see there for the step study).  The map is smooth in the initial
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
(P_M, P_I, P_K, P_C, P_L0, P_LDEV, P_OMEGA, P_PHASE, P_HX, P_HY, P_FX, P_FY, P_DAMPER, P_LIFTOFF,
 P_GX, P_GY, P_RELEASE, P_SIDE) = range(18)
N_PARAMS = 18
DAMPER_SPRING, DAMPER_TOTAL = 0.0, 1.0
LIFTOFF_TOTAL, LIFTOFF_SPRING, LIFTOFF_CLAW = 0.0, 1.0, 2.0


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
    out[3] = f * ux / P[P_M] + P[P_GX]
    out[4] = f * uy / P[P_M] + P[P_GY]
    out[5] = (rx * f * uy - ry * f * ux) / P[P_I]


@numba.njit(cache=True)
def leg_angle_lo(s, P):
    """The leg angle beta in the lift-off convention (lls_control.conventions) of the stance side P_SIDE:
    pi - side * q, q the hip joint angle of the hip-to-foot direction, CCW from +y_B."""
    c = math.cos(s[2])
    sn = math.sin(s[2])
    hipx = s[0] + c * P[P_HX] - sn * P[P_HY]
    hipy = s[1] + sn * P[P_HX] + c * P[P_HY]
    dx = P[P_FX] - hipx
    dy = P[P_FY] - hipy
    bx = c * dx + sn * dy
    by = -sn * dx + c * dy
    beta = math.pi - P[P_SIDE] * math.atan2(-bx, by)
    return (beta + math.pi) % (2.0 * math.pi) - math.pi


@numba.njit(cache=True)
def liftoff_function(t, s, P):
    """Event function: total (or spring) leg force; stance ends where it crosses zero downwards.

    A clawed foot (LIFTOFF_CLAW) holds tension as well as compression, and is released where the leg
    has swept back to the release angle P_RELEASE (beta in the lift-off convention)."""
    if P[P_LIFTOFF] == LIFTOFF_CLAW:
        return leg_angle_lo(s, P) - P[P_RELEASE]
    f, fs, ux, uy, rx, ry = leg_forces(t, s, P)
    if P[P_LIFTOFF] == LIFTOFF_SPRING:
        return fs
    return f


def rk4_tableau() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Classical 4th-order Runge-Kutta (A, b, c)."""
    A = np.zeros((4, 4))
    A[1, 0], A[2, 1], A[3, 2] = 0.5, 0.5, 1.0
    return A, np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]), np.array([0.0, 0.5, 0.5, 1.0])


def dop853_tableau() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 12-stage 8th-order propagating formula of Dormand-Prince 8(5,3), used here with a fixed step.

    Coefficients are taken from scipy (scipy.integrate._ivp.dop853_coefficients).
    """
    from scipy.integrate._ivp import dop853_coefficients as d

    n = d.N_STAGES
    return np.ascontiguousarray(d.A[:n, :n]), np.ascontiguousarray(d.B), np.ascontiguousarray(d.C[:n])


@numba.njit(cache=True)
def rk_step(t, s, h, P, out, A, b, c, K, tmp):
    """One explicit Runge-Kutta step with tableau (A, b, c); K is stage workspace (stages x 6)."""
    n = b.shape[0]
    for i in range(n):
        for q in range(6):
            acc = s[q]
            for j in range(i):
                if A[i, j] != 0.0:
                    acc += h * A[i, j] * K[j, q]
            tmp[q] = acc
        stance_rhs(t + c[i] * h, tmp, P, K[i])
    for q in range(6):
        acc = 0.0
        for i in range(n):
            acc += b[i] * K[i, q]
        out[q] = s[q] + h * acc


@numba.njit(cache=True)
def integrate_stance(s0, P, h, t_max, out, record, A, b, c):
    """Integrate one stance from ``s0`` until lift-off.

    Writes the lift-off state into ``out`` and returns the stance duration,
    or -1.0 if the leg force is not positive right after touch-down, or
    -2.0 if no lift-off happens before ``t_max``.  If ``record`` has rows,
    the grid states (t, s0..s5) are stored there, the lift-off state last,
    and the unused rows get t = nan.
    """
    s = s0.copy()
    nxt = np.empty(6)
    K = np.empty((b.shape[0], 6))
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
        rk_step(t, s, h, P, nxt, A, b, c, K, tmp)
        g = liftoff_function(t + h, nxt, P)
        step += 1
        if step == 1 and g <= 0.0 and P[P_LIFTOFF] != LIFTOFF_CLAW:
            # the leg must load up after touch-down (g(0) = 0 exactly for spring-force lift-off)
            return -1.0
        if g <= 0.0 and g_prev > 0.0:
            # Illinois root search on the length of the last step
            a, ga = 0.0, g_prev
            bb, gb = h, g
            side = 0
            for _ in range(100):
                dt = (a * gb - bb * ga) / (gb - ga)
                rk_step(t, s, dt, P, nxt, A, b, c, K, tmp)
                gd = liftoff_function(t + dt, nxt, P)
                if gd > 0.0:
                    a, ga = dt, gd
                    if side == -1:
                        gb *= 0.5
                    side = -1
                else:
                    bb, gb = dt, gd
                    if side == 1:
                        ga *= 0.5
                    side = 1
                if bb - a < 1e-15 or gd == 0.0:
                    break
            rk_step(t, s, bb, P, out, A, b, c, K, tmp)
            if n_rec > step:
                record[step, 0] = t + bb
                for i in range(6):
                    record[step, i + 1] = out[i]
                record[step + 1 :, 0] = np.nan
            return t + bb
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


def integrate(s0: np.ndarray, P: np.ndarray, h: float, t_max: float, tableau) -> tuple[np.ndarray, float]:
    """Lift-off state and stance duration (negative duration = failure, see integrate_stance)."""
    out = np.full(6, np.nan)
    t = integrate_stance(np.ascontiguousarray(s0, dtype=float), P, h, t_max, out, _NO_RECORD, *tableau)
    return out, t


def integrate_recorded(s0: np.ndarray, P: np.ndarray, h: float, t_max: float, tableau) -> tuple[np.ndarray, float, np.ndarray]:
    """As :func:`integrate`, plus the trajectory on the grid (rows t, x, y, theta, vx, vy, theta_dot)."""
    n = int(math.ceil(t_max / h)) + 2
    rec = np.full((n, 7), np.nan)
    out = np.full(6, np.nan)
    t = integrate_stance(np.ascontiguousarray(s0, dtype=float), P, h, t_max, out, rec, *tableau)
    rec = rec[np.isfinite(rec[:, 0])]
    return out, t, rec


def forces_along(rec: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Leg force on the body (Fx, Fy) and compressive magnitude f along a recorded trajectory."""
    res = np.empty((rec.shape[0], 3))
    for i in range(rec.shape[0]):
        f, fs, ux, uy, rx, ry = leg_forces(rec[i, 0], rec[i, 1:], P)
        res[i] = (f * ux, f * uy, f)
    return res


@numba.njit(cache=True)
def touchdown_to_liftoff(v, delta, theta, theta_dot, beta_td, P, side, body_delta, h, t_max, res, tab_a, tab_b, tab_c):
    """The whole stance map in compiled code (no Python overhead per call).

    Places the foot from the touch-down state (P's hip coordinates must be
    those of the stance ``side``: +1 left, -1 right; ``body_delta`` 1.0 if
    delta is measured from the body axis), integrates to lift-off and writes
    ``res = (v, delta, theta, theta_dot, beta_lo, duration)`` at lift-off.
    Foot placement and angles follow lls_control.conventions (hip angle
    q = side * beta_td, directions (-sin a, cos a) from +y).
    """
    c = math.cos(theta)
    sn = math.sin(theta)
    hx = c * P[P_HX] - sn * P[P_HY]
    hy = sn * P[P_HX] + c * P[P_HY]
    l_td = _rest_length(0.0, P[P_L0], P[P_LDEV], P[P_OMEGA], P[P_PHASE])
    a = theta + side * beta_td
    P[P_FX] = hx - l_td * math.sin(a)
    P[P_FY] = hy + l_td * math.cos(a)
    P[P_SIDE] = side
    head = delta + theta if body_delta == 1.0 else delta
    s0 = np.empty(6)
    s0[0] = 0.0
    s0[1] = 0.0
    s0[2] = theta
    s0[3] = -v * math.sin(head)
    s0[4] = v * math.cos(head)
    s0[5] = theta_dot
    out = np.empty(6)
    dur = integrate_stance(s0, P, h, t_max, out, np.empty((0, 7)), tab_a, tab_b, tab_c)
    if dur < 0.0:
        res[5] = dur
        return
    th = out[2]
    beta_lo = leg_angle_lo(out, P)          # P_SIDE = side, set above
    heading = math.atan2(-out[3], out[4])
    res[0] = math.sqrt(out[3] * out[3] + out[4] * out[4])
    res[1] = heading - th if body_delta == 1.0 else heading
    res[2] = th
    res[3] = out[5]
    res[4] = beta_lo
    res[5] = dur
