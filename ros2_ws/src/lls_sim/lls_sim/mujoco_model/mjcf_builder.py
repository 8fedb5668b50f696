"""MJCF of the distributed-mass robot, generated from a :class:`RobotDesign`.

Never hand-edit the XML: change the parameters (config/robot.yaml) instead.

World frame REP-103 (x forward, y left, z up); the robot moves in the plane
z = const: the body has two slide joints (``root_x``, ``root_y``) and a yaw
hinge (``root_yaw``).  Gravity is off in MuJoCo (nothing moves vertically);
the casters' normal load m g enters only through the caster friction, applied
by :class:`.robot_sim.RobotSim`.  Contacts are disabled: legs and body never
collide in the plane model, and the feet are held by equality constraints.

Each leg (Fig. 3), a chain hanging from its hip on the body::

    <side>_leg     hinge  <side>_hip      (hip motor; q = CCW angle from body +x to hip->foot,
                                            lls_control.conventions)
      <side>_crank_link  hinge <side>_crank  (crank motor; axis +z left, -z right, so that the
                                              crank angle alpha is the same number on both sides)
        <side>_rod       hinge <side>_rod_pivot (passive)
      <side>_slider      slide <side>_slider  (passive, along the leg axis)
        <side>_foot      slide <side>_piston  (spring k || damper c, range [-max_compression, 0])

    equality <side>_rod_loop : connect rod tip <-> slider pin (closes the crank-slider loop)
    equality <side>_foot_pin : connect foot <-> world (switched at touch-down / lift-off)
    tendon   <side>_leg_damper: hip -> foot distance; with leg.damper_on = "total" the
             damper c acts on its rate (RobotSim switches it on for the stance leg only),
             with "piston" the damper is the piston joint's damping.

At qpos = 0 the crank points along the leg axis (alpha = 0) and the rod is
straight, which is a consistent closed configuration, so the compiler's loop
anchors are exact.

Motor rotors: a rotor of inertia J (motor + gearhead input) turning at N
times the joint rate relative to its stator has kinetic energy
(1/2) J (w_stator + N qd)^2 = (1/2) J w_s^2 + J N w_s qd + (1/2) J N^2 qd^2.
Putting all of J N^2 into the joint ``armature`` would make the stator (the
body for a hip, the leg housing for a crank) feel the full N^2 J qdd
reaction, N times too much.  So the driven body (leg housing / crank link)
gets J N of extra inertia about the joint axis (this reproduces the coupling
term exactly) and the armature is J N (N - 1); only the negligible
(N - 1) J w_s^2 / 2 is extra.  See :func:`rotor_split`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .motors import MotorSet
from .robot_params import RobotDesign

SIDES = ("left", "right")
SIDE_SIGN = {"left": 1, "right": -1}
#: Height of the plane of motion above the ground (visual only).
PLANE_HEIGHT = 0.05


@dataclass(frozen=True)
class LegGeometry:
    """Derived positions along the leg axis (from the hip), in metres."""

    crank_pivot: float     # a
    slider_origin: float   # a + r + L: slider pin at alpha = 0 (slider joint = 0)
    piston_offset: float   # slider pin -> foot with the piston at rest

    @classmethod
    def from_design(cls, design: RobotDesign) -> "LegGeometry":
        leg = design.leg
        a, r, L = leg.crank_pivot_offset, leg.crank_length, leg.rod_length
        return cls(
            crank_pivot=a,
            slider_origin=a + r + L,
            piston_offset=leg.rest_length - a - math.sqrt(L * L - r * r),
        )


def rotor_split(gm) -> tuple[float, float]:
    """(armature, extra inertia of the driven body) for a geared motor: (J N (N-1), J N)."""
    j = gm.motor.rotor_inertia + gm.gearhead.inertia
    n = gm.ratio
    return j * n * (n - 1.0), j * n


def _f(x: float) -> str:
    return f"{x:.9g}"


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _rod_inertia(mass: float, length: float, extra_z: float = 0.0) -> str:
    """Diagonal inertia of a thin rod along x, about its centre (plus ``extra_z`` about z)."""
    i = mass * length * length / 12.0
    return _vec(max(i * 1e-2, 1e-9) + extra_z, max(i, 1e-9) + extra_z, max(i, 1e-9) + extra_z)


def _leg_xml(design: RobotDesign, motors: MotorSet, side: str) -> str:
    leg, geo = design.leg, LegGeometry.from_design(design)
    s = SIDE_SIGN[side]
    hx, hy = design.hip_position(side)
    r, L = leg.crank_length, leg.rod_length
    tc = design.numerics.constraint_timeconst
    hip_armature, hip_extra = rotor_split(motors.hip)
    crank_armature, crank_extra = rotor_split(motors.crank)
    hi = leg.housing_yaw_inertia + hip_extra
    color = "0.2 0.4 0.8 1" if side == "left" else "0.8 0.3 0.2 1"
    piston_damping = leg.damping if leg.damper_on == "piston" else 0.0
    return f"""
    <body name="{side}_leg" pos="{_vec(hx, hy, 0)}">
      <joint name="{side}_hip" type="hinge" axis="0 0 1" armature="{_f(hip_armature)}"/>
      <site name="{side}_hip_site" pos="0 0 0" size="0.004"/>
      <inertial pos="{_vec(leg.housing_com, 0, 0)}" mass="{_f(leg.housing_mass)}" diaginertia="{_vec(hi, hi, hi)}"/>
      <geom name="{side}_housing" type="capsule" size="0.008" fromto="{_vec(0, 0, 0, geo.crank_pivot + r + L, 0, 0)}" rgba="0.6 0.6 0.6 1"/>
      <body name="{side}_crank_link" pos="{_vec(geo.crank_pivot, 0, 0.012)}">
        <joint name="{side}_crank" type="hinge" axis="{_vec(0, 0, s)}" armature="{_f(crank_armature)}"/>
        <inertial pos="{_vec(r / 2, 0, 0)}" mass="{_f(leg.crank_mass)}" diaginertia="{_rod_inertia(leg.crank_mass, r, crank_extra)}"/>
        <geom type="capsule" size="0.004" fromto="{_vec(0, 0, 0, r, 0, 0)}" rgba="{color}"/>
        <body name="{side}_rod" pos="{_vec(r, 0, 0)}">
          <joint name="{side}_rod_pivot" type="hinge" axis="{_vec(0, 0, s)}"/>
          <inertial pos="{_vec(L / 2, 0, 0)}" mass="{_f(leg.rod_mass)}" diaginertia="{_rod_inertia(leg.rod_mass, L)}"/>
          <geom type="capsule" size="0.003" fromto="{_vec(0, 0, 0, L, 0, 0)}" rgba="0.9 0.9 0.2 1"/>
        </body>
      </body>
      <body name="{side}_slider" pos="{_vec(geo.slider_origin, 0, 0.012)}">
        <joint name="{side}_slider" type="slide" axis="1 0 0"/>
        <inertial pos="{_vec(geo.piston_offset / 2, 0, 0)}" mass="{_f(leg.slider_mass)}" diaginertia="{_rod_inertia(leg.slider_mass, geo.piston_offset)}"/>
        <geom type="capsule" size="0.006" fromto="{_vec(0, 0, 0, geo.piston_offset * 0.6, 0, 0)}" rgba="{color}"/>
        <body name="{side}_foot" pos="{_vec(geo.piston_offset, 0, -0.012)}">
          <joint name="{side}_piston" type="slide" axis="1 0 0" limited="true" range="{_vec(-leg.max_compression, 0)}"
                 stiffness="{_f(leg.stiffness)}" springref="0" damping="{_f(piston_damping)}"/>
          <inertial pos="0 0 0" mass="{_f(leg.piston_mass)}" diaginertia="1e-7 1e-7 1e-7"/>
          <geom type="capsule" size="0.004" fromto="{_vec(-geo.piston_offset * 0.5, 0, 0, 0, 0, 0)}" rgba="0.3 0.3 0.3 1"/>
          <geom name="{side}_foot_geom" type="sphere" size="0.01" rgba="{color}"/>
          <site name="{side}_foot_site" pos="0 0 0" size="0.005"/>
        </body>
      </body>
    </body>""", f"""
    <connect name="{side}_rod_loop" body1="{side}_rod" body2="{side}_slider" anchor="{_vec(L, 0, 0)}"
             solref="{_vec(tc, 1)}"/>
    <connect name="{side}_foot_pin" body1="{side}_foot" anchor="0 0 0" active="false" solref="{_vec(tc, 1)}"/>""", f"""
    <spatial name="{side}_leg_damper" damping="0" width="0.001" rgba="0 0 0 0">
      <site site="{side}_hip_site"/>
      <site site="{side}_foot_site"/>
    </spatial>"""


def build_mjcf(design: RobotDesign, motors: MotorSet) -> str:
    """The MJCF string of the robot for ``design`` and ``motors``."""
    body = design.body
    bx, by, bz = body.visual_size
    # Body inertia: yaw about the COM is the design value; the other two only keep MuJoCo happy.
    iz = body.yaw_inertia
    # Planar world: gravity is its in-plane part only (zero on level ground; the casters carry the rest).
    gx, gy = design.terrain.plane_gravity(design.casters.gravity)
    legs, equalities, tendons = zip(*(_leg_xml(design, motors, side) for side in SIDES))
    # The impedance law as MuJoCo evaluates it every physics step (lls_control.impedance.impedance_affine):
    # force = ctrl + biasprm[1] q + biasprm[2] qd, clamped to forcerange (the drive envelope);
    # RobotSim writes ctrl, biasprm and forcerange once per control period.
    actuators = "\n".join(
        f'    <general name="{side}_{j}" joint="{side}_{j}" gainprm="1" biastype="affine" biasprm="0 0 0"'
        f' forcelimited="true" forcerange="-1 1"/>'
        for side in SIDES for j in ("hip", "crank"))
    return f"""<mujoco model="lls_runner">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(design.numerics.physics_dt)}" gravity="{_f(gx)} {_f(gy)} 0" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" rgb2="0.7 0.7 0.7" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="400 400" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="ground" type="plane" size="50 50 0.1" pos="0 0 {_f(-PLANE_HEIGHT)}" material="grid"/>
    <body name="torso" pos="0 0 0">
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_y" type="slide" axis="0 1 0"/>
      <joint name="root_yaw" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{_f(body.mass)}" diaginertia="{_vec(iz / 2, iz / 2, iz)}"/>
      <geom name="torso_box" type="box" size="{_vec(bx / 2, by / 2, bz / 2)}" rgba="0.25 0.25 0.3 1"/>
      <geom name="nose" type="sphere" size="0.012" pos="{_vec(bx / 2, 0, bz / 2)}" rgba="1 1 1 1"/>
      <site name="com" pos="0 0 0" size="0.006"/>
      <camera name="track" mode="trackcom" pos="0 -0.35 0.55" xyaxes="1 0 0 0 0.85 0.53"/>
{''.join(legs)}
    </body>
  </worldbody>
  <equality>{''.join(equalities)}
  </equality>
  <tendon>{''.join(tendons)}
  </tendon>
  <actuator>
{actuators}
  </actuator>
</mujoco>
"""


def build_model(design: RobotDesign, motors: MotorSet):
    """Compiled ``mujoco.MjModel`` for the design."""
    import mujoco

    return mujoco.MjModel.from_xml_string(build_mjcf(design, motors))
