r"""The one place where the angle and sign conventions of the LLS runner are written down.

Everything else (the leg-angle law, the crank trajectory, the rigid-body
analysis, the MuJoCo model, the nodes) imports from here.  SI units, radians.

Frames
------
The paper (Fig. 2) runs along **+y**.  We keep the paper's frame for the
analysis ("paper frame", W) and give converters to the REP-103 frame used by
ROS (x forward, y left, z up)::

        paper / analysis frame W                 REP-103 (ROS) frame
                 +y  (forward travel)                   +x (forward)
                  ^                                      ^
                  |                                      |
        left  <---+---> +x (right)           +y (left) <-+
                  |                                      |
               z up (out of page)                     z up
        right-handed: x right, y forward, z up   x_ros = y_W,  y_ros = -x_W

Body frame B: origin at the centre of mass (COM), +y_B along the body's
long axis (nose), +x_B to the body's right, z up.  Body coordinates of a hip
(the centre of pressure, COP) are written (d1, d2) = (x_B, y_B): d1 lateral
(positive = right), d2 fore-aft (positive = ahead of the COM).

State angles (all measured counter-clockwise about +z, i.e. positive = "to the left")
------------------------------------------------------------------------------------
::

                 +y_W
                  ^     ^ +y_B (body axis)
                  |    /      velocity v
                  |θ  /  δ  /
                  |  /    /      theta     : body axis +y_B measured from +y_W (CCW +)
                  | /   /        delta     : COM velocity heading measured from the
                  |/  /                      BODY axis +y_B (CCW +); the inertial heading
                  | /                        of the velocity is theta + delta
                  |/                         (adopted: it reproduces Fig. 7, see
        ----------+----------> +x_W           docs/rigid_body_model.md)
                                 theta_dot = d theta / dt (CCW +)

Leg angle beta (body frame, in (0, pi/2))
-----------------------------------------
beta is the angle between the body's fore-aft axis and the hip->foot vector,
always positive, measured towards the stance side:

* touch-down, ``beta_td``: from the body's **forward** axis +y_B;
* lift-off, ``beta_lo``: from the body's **rearward** axis -y_B.

So in a symmetric (undamped) gait the leg sweeps symmetrically about the
body's lateral axis and ``beta_td == beta_lo``::

             LEFT stance (foot on the left)       RIGHT stance (mirror image)
                         +y_B                              +y_B
              foot@TD    ^                                  ^    foot@TD
                  \ βtd  |                                  | βtd /
                   \     |                                  |    /
                    \    |                                  |   /
          <- left    o===+===  (body)                 ===+===o    right ->
                    /    |                                  |   \\
                   / βlo |                                  | βlo \\
              foot@LO                                                foot@LO

"Left" stance means the foot is on the body's left (-x_B) side; the leg is a
spring, so it pushes the body to the right.  In a periodic gait the body
therefore touches down on the left leg while heading left (delta > 0) and
leaves heading right; the right stance is the mirror image x -> -x.

The stance hip of the left leg sits on the left of the COM, at
``(d1, d2) = (-|d1|, d2)`` in body coordinates (x_B positive to the right);
the right leg's at ``(+|d1|, d2)``.  The paper writes (d1, d2) = (+-0.06, -0.04) m.

Hip joint angle (what a servo sees)
-----------------------------------
The hip joint angle ``q`` of a leg is the CCW angle from +y_B to the
hip->foot vector.  Left leg: ``q = beta_td`` at touch-down, ``q = pi - beta_lo``
at lift-off.  Right leg: ``q = -beta_td`` and ``q = -(pi - beta_lo)``.
:func:`leg_angle_to_hip_angle` and :func:`hip_angle_to_leg_angle` convert.

Crank phase (eq. 1)
-------------------
``l(t) = l0 - l_dev * sin(omega * t + phase_td)`` with t since touch-down.
The paper says "phi = pi/2 at touch-down", read as the crank *angle* of the
crank-slider: a crank at 90 deg to the slider has the slider at mid-stroke,
so the leg touches down at rest length l0 and first shortens (the leg acts
as a brake, energy removed) then lengthens (energy added).  In the sine of
eq. (1) this is ``phase_td = 0`` (:data:`CRANK_PHASE_TD`);
the crank angle is ``phase_td + pi/2``.  See crank_trajectory.py and
docs/rigid_body_model.md for the convention sweep against the paper's Fig. 7.

Leg force (rigid-body model, lls_sim.rigid_body)
------------------------------------------------
Compressive leg force ``f = k (l(t) - L) - c L'`` with L the hip-foot
distance: the damper acts on the total leg-length rate L' (an external,
hip-to-foot loss), and the stance ends when the *spring* force
``k (l - L)`` returns to zero (the spring is back at its actuated rest
length).  Together with delta from the body axis, the stance-side hip and
``phase_td = 0`` this is the combination that reproduces Fig. 7 (the sweep
of all 32 combinations is in docs/rigid_body_model.md).
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np

Side = Literal["left", "right"]
Event = Literal["td", "lo"]

#: Adopted phase of eq. (1) at touch-down, inside the sine (see module docstring).
CRANK_PHASE_TD: float = 0.0
#: The crank angle of the crank-slider at touch-down implied by CRANK_PHASE_TD.
CRANK_ANGLE_AT_TD: float = CRANK_PHASE_TD + math.pi / 2.0


def side_sign(side: Side) -> int:
    """+1 for the left leg, -1 for the right leg (the sign of q = s * beta_td)."""
    if side == "left":
        return 1
    if side == "right":
        return -1
    raise ValueError(f"side must be 'left' or 'right', got {side!r}")


def other_side(side: Side) -> Side:
    """The leg that touches down when ``side`` lifts off."""
    return "right" if side_sign(side) == 1 else "left"


def check_leg_angle(beta: float, name: str = "beta") -> float:
    """Return ``beta`` as float if it is inside the open interval (0, pi/2), else raise."""
    b = float(beta)
    if not (0.0 < b < math.pi / 2.0) or not math.isfinite(b):
        raise ValueError(f"{name} = {beta!r} rad is outside (0, pi/2)")
    return b


def leg_angle_to_hip_angle(beta: float, side: Side, event: Event = "td") -> float:
    """Hip joint angle q (CCW from +y_B to hip->foot) for leg angle ``beta``.

    ``event='td'``: beta measured from +y_B; ``event='lo'``: from -y_B.
    """
    s = side_sign(side)
    if event == "td":
        return s * float(beta)
    if event == "lo":
        return s * (math.pi - float(beta))
    raise ValueError(f"event must be 'td' or 'lo', got {event!r}")


def hip_angle_to_leg_angle(q: float, side: Side, event: Event = "td") -> float:
    """Inverse of :func:`leg_angle_to_hip_angle`."""
    s = side_sign(side)
    if event == "td":
        return s * float(q)
    if event == "lo":
        return math.pi - s * float(q)
    raise ValueError(f"event must be 'td' or 'lo', got {event!r}")


def direction_from_angle(angle_from_y: float) -> np.ndarray:
    """Unit vector at CCW angle ``angle_from_y`` from +y in an (x right, y forward) frame."""
    return np.array([-math.sin(angle_from_y), math.cos(angle_from_y)])


def angle_from_direction(vec) -> float:
    """CCW angle from +y of a planar vector (x right, y forward); inverse of direction_from_angle."""
    return math.atan2(-float(vec[0]), float(vec[1]))


def leg_direction_inertial(beta: float, side: Side, theta: float, event: Event = "td") -> np.ndarray:
    """Unit hip->foot vector in the paper frame W for a body at yaw ``theta``."""
    return direction_from_angle(theta + leg_angle_to_hip_angle(beta, side, event))


def hip_offset_body(d1: float, d2: float, side: Side) -> np.ndarray:
    """Body coordinates (x_B right, y_B forward) of the stance hip of ``side``.

    ``d1`` is the lateral magnitude (sign ignored), ``d2`` fore-aft (negative = behind).
    """
    return np.array([-side_sign(side) * abs(float(d1)), float(d2)])


def rotation(theta: float) -> np.ndarray:
    """2x2 matrix taking body coordinates to paper-frame coordinates at yaw ``theta``."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def velocity_from_heading(v: float, delta: float, theta: float) -> np.ndarray:
    """Paper-frame COM velocity (vx, vy) from speed ``v``, body-relative heading ``delta`` and yaw ``theta``."""
    return float(v) * direction_from_angle(float(theta) + float(delta))


def heading_from_velocity(vx: float, vy: float, theta: float) -> tuple[float, float]:
    """(speed v, body-relative heading delta) of a paper-frame velocity for a body at yaw ``theta``."""
    heading = angle_from_direction((vx, vy)) - float(theta)
    return math.hypot(vx, vy), (heading + math.pi) % (2.0 * math.pi) - math.pi


def paper_to_ros(x_w: float, y_w: float) -> tuple[float, float]:
    """Paper-frame (x right, y forward) -> REP-103 (x forward, y left)."""
    return float(y_w), -float(x_w)


def ros_to_paper(x_ros: float, y_ros: float) -> tuple[float, float]:
    """REP-103 (x forward, y left) -> paper frame (x right, y forward)."""
    return -float(y_ros), float(x_ros)


def yaw_paper_to_ros(theta: float) -> float:
    """Body yaw: paper theta is measured from +y_W, REP-103 yaw from +x_ros (= +y_W), both CCW."""
    return float(theta)


def mirror_state(v: float, delta: float, theta: float, theta_dot: float) -> tuple[float, float, float, float]:
    """The left/right mirror x -> -x applied to a touch-down state (v, delta, theta, theta_dot)."""
    return float(v), -float(delta), -float(theta), -float(theta_dot)
