"""Benchmark of the rigid-body LLS return map against a plain scipy.integrate.solve_ivp baseline.

Run:  PYTHONPATH=ros2_ws/src/lls_control:ros2_ws/src/lls_sim .venv/bin/python benchmarks/bench_rigid_body.py

Prints, side by side in one run:
  * time per return-map evaluation (one stance to lift-off),
  * time per periodic-gait solve (Newton shooting at the Fig. 7 gait),
  * agreement of the two fixed points (must be < 1e-8),
  * the whole 15 x 15 gait surface with eigenvalues (project: measured; baseline:
    one measured row of 15 gaits, extrapolated to 15 rows on 2 cores),
  * the "before" figures: the project's first kernel (RK4, h = 2e-4 s) and the
    RK8 kernel with numba disabled.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from lls_sim.rigid_body.params import SECTION_IV_A, LLSParams
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import LiftOff, ReturnMap
from lls_sim.rigid_body.stability import nontrivial_eigenvalues, stance_jacobian, step_jacobian
from lls_sim.rigid_body.sweeps import compute_gait_surface


class ScipyReturnMap:
    """The same left-stance map (adopted conventions) with solve_ivp DOP853, rtol 1e-10, terminal event.

    Level ground, every stance a left one mirrored (the mirrored step map's, as ReturnMap's default)."""

    mirrored = True

    def __init__(self, params: LLSParams = SECTION_IV_A, rtol: float = 1e-10, atol: float = 1e-12):
        self.params = params
        self.rtol, self.atol = rtol, atol

    def require_mirrored(self, what: str) -> None:
        """ReturnMap's check: this map always mirrors its stances."""

    def lift_off(self, v, delta, theta, theta_dot, beta_td, omega):
        p = self.params
        hx, hy = -abs(p.d1), p.d2
        c, s = math.cos(theta), math.sin(theta)
        a = theta + beta_td
        fx = c * hx - s * hy - p.l0 * math.sin(a)  # l(0) = l0 with phase 0
        fy = s * hx + c * hy + p.l0 * math.cos(a)
        head = theta + delta
        y0 = [0.0, 0.0, theta, -v * math.sin(head), v * math.cos(head), theta_dot]
        m, I, k, cd, l0, ld = p.m, p.I, p.k, p.c, p.l0, p.l_dev

        def leg(t, y):
            ct, st = math.cos(y[2]), math.sin(y[2])
            rx, ry = ct * hx - st * hy, st * hx + ct * hy
            px, py = y[0] + rx - fx, y[1] + ry - fy
            L = math.hypot(px, py)
            return rx, ry, px / L, py / L, L, l0 - ld * math.sin(omega * t)

        def rhs(t, y):
            rx, ry, ux, uy, L, lt = leg(t, y)
            Ld = ux * (y[3] - y[5] * ry) + uy * (y[4] + y[5] * rx)
            f = k * (lt - L) - cd * Ld
            return [y[3], y[4], y[5], f * ux / m, f * uy / m, (rx * f * uy - ry * f * ux) / I]

        def event(t, y):
            _, _, _, _, L, lt = leg(t, y)
            return lt - L if t > 1e-9 else 1.0

        event.terminal, event.direction = True, -1
        sol = solve_ivp(rhs, (0.0, 2.0), y0, method="DOP853", rtol=self.rtol, atol=self.atol, events=event)
        t1, y1 = sol.t_events[0][0], sol.y_events[0][0]
        rx, ry, ux, uy, _, _ = leg(t1, y1)
        ct, st = math.cos(y1[2]), math.sin(y1[2])
        bx, by = ct * (-ux) + st * (-uy), -st * (-ux) + ct * (-uy)  # hip->foot in body frame
        beta_lo = math.atan2(-bx, -by)
        heading = math.atan2(-y1[3], y1[4])
        return LiftOff(math.hypot(y1[3], y1[4]), heading - y1[2], y1[2], y1[5], beta_lo, t1)


def _time(fn, n):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def _gait_with_eig(rm, beta, delta, guess=None):
    g = find_periodic_gait(rm, beta, delta, guess=guess)
    D = stance_jacobian(rm, g)
    return g, nontrivial_eigenvalues(step_jacobian(D, None)).max_abs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--smoke", action="store_true", help="a short run: the script runs and prints its figures "
                    "(the suite runs it; the figures mean nothing): a 3 x 3 surface, few repeats")
    args = ap.parse_args()
    size = 3 if args.smoke else 15
    rm = ReturnMap()
    base = ScipyReturnMap()
    z = (1.0255, 0.16, -0.0206, -0.9072, 1.04, 23.37)
    rm.lift_off(*z)  # numba compile / cache load
    t_map = _time(lambda: rm.lift_off(*z), 300 // (100 if args.smoke else 1))
    t_map_base = _time(lambda: base.lift_off(*z), 10 // (10 if args.smoke else 1))
    rm4 = ReturnMap(method="rk4")
    rm4.lift_off(*z)
    t_map_rk4 = _time(lambda: rm4.lift_off(*z), 100 // (100 if args.smoke else 1))
    a, b = rm.lift_off(*z), base.lift_off(*z)
    map_diff = max(abs(a.v - b.v), abs(a.delta - b.delta), abs(a.theta - b.theta), abs(a.theta_dot - b.theta_dot),
                   abs(a.beta_lo - b.beta_lo))

    t0 = time.perf_counter()
    g = find_periodic_gait(rm, 1.04, 0.16)
    t_solve = time.perf_counter() - t0
    t0 = time.perf_counter()
    gb = find_periodic_gait(base, 1.04, 0.16)
    t_solve_base = time.perf_counter() - t0
    fp_diff = float(np.max(np.abs(np.array([g.v, g.theta, g.theta_dot, g.omega / 20.0]) -
                                  np.array([gb.v, gb.theta, gb.theta_dot, gb.omega / 20.0]))))

    betas, deltas = np.linspace(1.0, 1.14, size), np.linspace(0.05, 0.4, size)
    t0 = time.perf_counter()
    surf = compute_gait_surface(betas, deltas, progress=None)
    me = surf.max_eigenvalues()
    t_surface = time.perf_counter() - t0

    # baseline: one row (beta = 1.04) of the surface with eigenvalues, continuation along delta
    t0 = time.perf_counter()
    guess = None
    n_row = 0
    for d in deltas:
        try:
            gg, _ = _gait_with_eig(base, 1.04, float(d), guess)
            guess = (gg.v, gg.theta, gg.theta_dot, gg.omega)
            n_row += 1
        except Exception:  # noqa: BLE001 - a missing gait only shortens the row
            pass
    t_row_base = time.perf_counter() - t0
    t_surface_base = t_row_base * len(betas) / 2.0  # 15 rows on 2 cores

    # "before": the same kernel interpreted by Python (numba disabled)
    code = ("import time; from lls_sim.rigid_body.return_map import ReturnMap; rm=ReturnMap(); "
            f"z={z!r}; rm.lift_off(*z); t=time.perf_counter(); rm.lift_off(*z); print(time.perf_counter()-t)")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    try:
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
        t_map_nojit = float(out.stdout.strip())
    except (ValueError, subprocess.TimeoutExpired):
        t_map_nojit = float("nan")

    print("rigid-body LLS benchmark (Fig. 7 gait, Section IV-A parameters), 2-core machine")
    print(f"  return map, project (numba, fixed-step RK8 h={rm.h:g} s, exact event): {t_map * 1e3:8.3f} ms")
    print(f"  return map, project numba RK4 h=2e-4 s (before)     : {t_map_rk4 * 1e3:8.3f} ms")
    print(f"  return map, project RK8 with numba disabled (before): {t_map_nojit * 1e3:8.1f} ms")
    print(f"  return map, baseline solve_ivp DOP853 rtol 1e-10    : {t_map_base * 1e3:8.2f} ms"
          f"   -> speed-up {t_map_base / t_map:6.1f}x")
    print(f"  lift-off state difference project vs baseline       : {map_diff:.1e}")
    print(f"  periodic-gait solve, project                        : {t_solve * 1e3:8.2f} ms ({g.iterations} Newton iterations)")
    print(f"  periodic-gait solve, baseline                       : {t_solve_base * 1e3:8.1f} ms"
          f"   -> speed-up {t_solve_base / t_solve:6.1f}x")
    print(f"  fixed points agree to                               : {fp_diff:.1e} (v, theta, theta_dot, omega/20)")
    print(f"  {size}x{size} surface + eigenvalues, project (2 processes)  : {t_surface:8.2f} s "
          f"({int(surf.found.sum())} gaits, {int(np.sum(me < 1))} stable)")
    print(f"  {size}x{size} surface + eigenvalues, baseline (1 row of {n_row} measured {t_row_base:.1f} s, "
          f"x{size} rows / 2 cores) : {t_surface_base:8.1f} s")
    print("  bar: the two fixed points agree to < 1e-8")


if __name__ == "__main__":
    main()
