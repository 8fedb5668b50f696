"""Return map of the rigid-body LLS on touch-down states (paper Section II; Schmitt & Holmes 2000).

The touch-down state of a stance is ``(v, delta, theta, theta_dot)``
(lls_control.conventions).  Position does not matter (the foot is placed
relative to the hip), so a stance maps a touch-down state and a leg angle to
the lift-off state; the next stance is the mirror image (x -> -x), so every
stance is computed as a LEFT stance and the step-to-step map is

    z_{n+1} = S( lift_off(z_n, beta_n^TD) ),   S(v, d, th, thd) = (v, -d, -th, -thd)

With the leg-angle law (lls_control.leg_angle_law, eqs. 2-4) the touch-down
angle is part of the state: ``Z = (v, delta, theta, theta_dot, beta^TD)``.
The crank rate ``omega`` (eq. 1) is an input of every stance.

Across the fall line of an incline the stances are not mirror images; with
``mirrored=False`` the map computes either side's stance in W
(:meth:`ReturnMap.lift_off` with ``side``) for the stride map of
:mod:`.traverse`, and refuses the mirrored step map.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from lls_control.conventions import (
    angle_from_direction,
    direction_from_angle,
    hip_angle_to_leg_angle,
    hip_offset_body,
    leg_angle_to_hip_angle,
    side_sign,
)
from lls_control.crank_trajectory import rest_length_value
from lls_control.leg_angle_law import LegAngleGains, next_touchdown_angle

from . import stance as st
from .incline import LEVEL, Incline
from .params import ADOPTED_CONVENTIONS, SECTION_IV_A, LLSParams, ModelConventions


#: default fixed integration steps [s] at the robot scale (scaled with sqrt(l0) for other sizes)
DEFAULT_STEPS = {"rk8": 8e-3, "rk4": 2e-4}


class StanceFailure(RuntimeError):
    """The stance has no valid lift-off (leg never loads, or never unloads)."""


@dataclass(frozen=True)
class LiftOff:
    """Result of one stance (a left one, unless the map is not mirrored): lift-off state (not mirrored),
    leg angle at lift-off, stance time."""

    v: float
    delta: float
    theta: float
    theta_dot: float
    beta_lo: float
    duration: float

    @property
    def mirrored(self) -> np.ndarray:
        """Touch-down state of the next (mirrored) stance."""
        return np.array([self.v, -self.delta, -self.theta, -self.theta_dot])


@dataclass(frozen=True)
class StanceTrajectory:
    """A recorded stance: time, state rows (x, y, theta, vx, vy, theta_dot), leg force, foot position."""

    t: np.ndarray
    states: np.ndarray
    force: np.ndarray  # (Fx, Fy, f_compressive) on the body
    foot: np.ndarray
    lift_off: LiftOff


class ReturnMap:
    """Touch-down to touch-down map of the actuated, damped rigid-body LLS."""

    def __init__(
        self,
        params: LLSParams = SECTION_IV_A,
        conventions: ModelConventions = ADOPTED_CONVENTIONS,
        step: Optional[float] = None,
        t_max: float = 2.0,
        method: str = "rk8",
        incline: Incline = LEVEL,
        release_angle: Optional[float] = None,
        mirrored: bool = True,
    ):
        """``incline``: the running plane (level by default); the map mirrors every stance, which holds
        only when running along the fall line (:class:`.incline.Incline`), unless ``mirrored`` is False:
        then any running direction is taken and only the per-side stances are offered (the stride map
        of :mod:`.traverse`). ``release_angle``: with
        ``conventions.liftoff_on == 'claw'``, the lift-off leg angle at which the clawed foot lets go.

        ``method`` 'rk8' (fixed-step 8th-order Dormand-Prince, default step 8e-3 s) or 'rk4'
        (classical, default step 2e-4 s); both agree with solve_ivp DOP853 at rtol 1e-12 to ~1e-11
        on the Fig. 7 gait (benchmarks/bench_rigid_body.py, docs/rigid_body_model.md)."""
        if method not in DEFAULT_STEPS:
            raise ValueError(f"method must be one of {sorted(DEFAULT_STEPS)}, got {method!r}")
        if step is None:
            step = DEFAULT_STEPS[method] * (params.l0 / SECTION_IV_A.l0) ** 0.5   # tuned on Section IV-A's leg
        if not (step > 0.0):
            raise ValueError(f"integration step must be > 0 s, got {step!r}")
        if mirrored and not incline.along_fall_line:
            raise ValueError(f"ReturnMap mirrors each stance, which holds only up or down the fall line "
                             f"(incline heading 0 or pi rad), got heading {incline.heading!r} rad")
        self.params = params
        self.conventions = conventions
        self.incline = incline
        self.mirrored = bool(mirrored)
        self.method = method
        self._tableau = st.rk4_tableau() if method == "rk4" else st.dop853_tableau()
        self.h = float(step)
        self.t_max = float(t_max)
        c = conventions
        self._damper = st.DAMPER_SPRING if c.damper_on == "spring" else st.DAMPER_TOTAL
        self._liftoff = {"total": st.LIFTOFF_TOTAL, "spring": st.LIFTOFF_SPRING, "claw": st.LIFTOFF_CLAW}[c.liftoff_on]
        if (c.liftoff_on == "claw") != (release_angle is not None):
            raise ValueError("a release_angle [rad] is needed with liftoff_on='claw' (a clawed foot), and only then")
        self.release_angle = release_angle
        self._hip_sign = 1.0 if c.hip_side == "stance" else -1.0
        self._P = {side: self._static_params(side) for side in ("left", "right")}
        self._res = np.empty(6)

    def _static_params(self, side: str) -> np.ndarray:
        p = self.params
        hip = self.hip_body(side)
        P = np.zeros(st.N_PARAMS)
        P[st.P_M], P[st.P_I], P[st.P_K], P[st.P_C] = p.m, p.I, p.k, p.c
        P[st.P_L0], P[st.P_LDEV], P[st.P_PHASE] = p.l0, p.l_dev, self.conventions.crank_phase_td
        P[st.P_HX], P[st.P_HY] = hip[0], hip[1]
        P[st.P_DAMPER], P[st.P_LIFTOFF] = self._damper, self._liftoff
        P[st.P_GX], P[st.P_GY] = self.incline.plane_gravity()
        P[st.P_RELEASE] = self.release_angle if self.release_angle is not None else 0.0
        P[st.P_SIDE] = side_sign(side)
        return P

    def require_mirrored(self, what: str) -> None:
        """ValueError unless the map mirrors its stances (``what`` needs the mirror image)."""
        if not self.mirrored:
            raise ValueError(f"{what} mirrors each stance; this ReturnMap was made with mirrored=False "
                             f"(incline heading {self.incline.heading!r} rad): use lls_sim.rigid_body.traverse")

    # ------------------------------------------------------------------ geometry
    def hip_body(self, side: str = "left") -> np.ndarray:
        """Body coordinates (x right, y forward) of the hip used for a stance of ``side``."""
        hip = hip_offset_body(self.params.d1, self.params.d2, side)
        hip[0] *= self._hip_sign
        return hip

    def touchdown_rest_length(self, omega: float) -> float:
        p = self.params
        return float(rest_length_value(0.0, p.l0, p.l_dev, omega, self.conventions.crank_phase_td))

    def inertial_heading(self, delta: float, theta: float) -> float:
        """Heading of the velocity from +y_W given the state's delta (inertial or body-relative)."""
        return delta if self.conventions.delta_frame == "inertial" else delta + theta

    def state_heading(self, heading: float, theta: float) -> float:
        return heading if self.conventions.delta_frame == "inertial" else heading - theta

    def _setup(self, v, delta, theta, theta_dot, beta_td, omega, side):
        p = self.params
        hip = self.hip_body(side)
        c, s = math.cos(theta), math.sin(theta)
        hip_w = np.array([c * hip[0] - s * hip[1], s * hip[0] + c * hip[1]])
        foot = hip_w + self.touchdown_rest_length(omega) * direction_from_angle(
            theta + leg_angle_to_hip_angle(beta_td, side, "td")
        )
        vel = v * direction_from_angle(self.inertial_heading(delta, theta))
        s0 = np.array([0.0, 0.0, theta, vel[0], vel[1], theta_dot])
        P = np.empty(st.N_PARAMS)
        P[st.P_M], P[st.P_I], P[st.P_K], P[st.P_C] = p.m, p.I, p.k, p.c
        P[st.P_L0], P[st.P_LDEV], P[st.P_OMEGA], P[st.P_PHASE] = p.l0, p.l_dev, omega, self.conventions.crank_phase_td
        P[st.P_HX], P[st.P_HY], P[st.P_FX], P[st.P_FY] = hip[0], hip[1], foot[0], foot[1]
        P[st.P_DAMPER], P[st.P_LIFTOFF] = self._damper, self._liftoff
        P[st.P_GX], P[st.P_GY] = self.incline.plane_gravity()
        P[st.P_RELEASE] = self.release_angle if self.release_angle is not None else 0.0
        P[st.P_SIDE] = side_sign(side)
        return s0, P, foot

    def _lift_off_from(self, out, duration, P, side) -> LiftOff:
        if duration == -1.0:
            raise StanceFailure("the leg force is not positive after touch-down")
        if duration < 0.0:
            raise StanceFailure(f"no lift-off within {self.t_max} s")
        theta = out[2]
        speed = math.hypot(out[3], out[4])
        heading = angle_from_direction((out[3], out[4]))
        c, s = math.cos(theta), math.sin(theta)
        hx, hy = P[st.P_HX], P[st.P_HY]
        hip = np.array([out[0] + c * hx - s * hy, out[1] + s * hx + c * hy])
        foot_body_dir = np.array([P[st.P_FX], P[st.P_FY]]) - hip
        bx = c * foot_body_dir[0] + s * foot_body_dir[1]  # R(theta)^T
        by = -s * foot_body_dir[0] + c * foot_body_dir[1]
        beta_lo = hip_angle_to_leg_angle(angle_from_direction((bx, by)), side, "lo")
        beta_lo = (beta_lo + math.pi) % (2 * math.pi) - math.pi
        return LiftOff(speed, self.state_heading(heading, theta), theta, out[5], beta_lo, duration)

    # ------------------------------------------------------------------ maps
    def lift_off(self, v, delta, theta, theta_dot, beta_td, omega, side: str = "left") -> LiftOff:
        """Integrate one stance from a touch-down state and return its lift-off (compiled fast path)."""
        P = self._P[side]
        P[st.P_OMEGA] = omega
        r = self._res
        st.touchdown_to_liftoff(float(v), float(delta), float(theta), float(theta_dot), float(beta_td), P,
                                float(side_sign(side)), 1.0 if self.conventions.delta_frame == "body" else 0.0,
                                self.h, self.t_max, r, *self._tableau)
        if r[5] == -1.0:
            raise StanceFailure("the leg force is not positive after touch-down")
        if r[5] < 0.0:
            raise StanceFailure(f"no lift-off within {self.t_max} s")
        return LiftOff(float(r[0]), float(r[1]), float(r[2]), float(r[3]), float(r[4]), float(r[5]))

    def lift_off_displaced(self, v, delta, theta, theta_dot, beta_td, omega,
                           side: str = "left") -> tuple[LiftOff, np.ndarray]:
        """:meth:`lift_off`, and the COM's displacement (x, y) in W over the stance [m] (the same compiled
        integrator, through :func:`.stance.integrate`)."""
        s0, P, _ = self._setup(v, delta, theta, theta_dot, beta_td, omega, side)
        out, duration = st.integrate(s0, P, self.h, self.t_max, self._tableau)
        return self._lift_off_from(out, duration, P, side), np.array([out[0], out[1]])

    def lift_off_reference(self, v, delta, theta, theta_dot, beta_td, omega, side: str = "left") -> LiftOff:
        """Same as :meth:`lift_off` with the set-up and post-processing in Python (cross-check)."""
        s0, P, _ = self._setup(v, delta, theta, theta_dot, beta_td, omega, side)
        out, duration = st.integrate(s0, P, self.h, self.t_max, self._tableau)
        return self._lift_off_from(out, duration, P, side)

    def stance_trajectory(self, v, delta, theta, theta_dot, beta_td, omega, side: str = "left") -> StanceTrajectory:
        """One stance with its recorded trajectory and leg force (for Fig. 7)."""
        s0, P, foot = self._setup(v, delta, theta, theta_dot, beta_td, omega, side)
        h_rec = self.h / 16.0  # a finer grid for plotting; same integrator
        out, duration, rec = st.integrate_recorded(s0, P, h_rec, self.t_max, self._tableau)
        lo = self._lift_off_from(out, duration, P, side)
        return StanceTrajectory(rec[:, 0], rec[:, 1:], st.forces_along(rec, P), foot, lo)

    def step(
        self,
        Z,
        omega: float,
        beta_des: Optional[tuple[float, float]] = None,
        gains: Optional[LegAngleGains] = None,
    ) -> np.ndarray:
        """Step map on Z = (v, delta, theta, theta_dot, beta_td).

        With ``beta_des = (beta_des_td, beta_des_lo)`` and ``gains`` the next
        touch-down angle comes from the leg-angle law (eqs. 2-4); without
        them the touch-down angle is held (the original LLS).
        """
        self.require_mirrored("the step map")
        v, delta, theta, theta_dot, beta_td = (float(x) for x in Z)
        lo = self.lift_off(v, delta, theta, theta_dot, beta_td, omega)
        if beta_des is None:
            beta_next = beta_td
        else:
            beta_next = next_touchdown_angle(beta_td, lo.beta_lo, beta_des[0], beta_des[1], gains or LegAngleGains())
        return np.append(lo.mirrored, beta_next)



def stance_energy(params: LLSParams, states: np.ndarray, L: np.ndarray, l: np.ndarray) -> np.ndarray:
    """Kinetic + spring energy along a stance (conserved when c = 0 and l_dev = 0)."""
    return 0.5 * params.m * (states[:, 3] ** 2 + states[:, 4] ** 2) + 0.5 * params.I * states[:, 5] ** 2 + 0.5 * params.k * (L - l) ** 2
