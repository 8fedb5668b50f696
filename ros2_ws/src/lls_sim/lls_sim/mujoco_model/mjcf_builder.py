"""MJCF of the distributed-mass robot, generated from a :class:`RobotDesign`.

Never hand-edit the XML: change the parameters (lls_description/robot.yaml) instead.
The robot is first a tree of data (:func:`robot_tree`: bodies, joints, inertials, shapes);
:func:`build_mjcf` writes it as MJCF, and :mod:`.urdf_builder` writes the same tree as the URDF
that ``/robot_description`` carries, so the two cannot differ.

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
from typing import Optional

from lls_description.motors import MotorSet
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


# --- the robot's tree: what the MJCF and the URDF (urdf_builder) are both written from ------------

@dataclass(frozen=True)
class Geom:
    """A shape of a body, in the body's frame, as MJCF gives it: a ``capsule`` from ``fromto``[:3] to
    ``fromto``[3:] of radius ``size[0]``, a ``sphere`` of radius ``size[0]`` at ``pos``, a ``box`` of
    half-sizes ``size`` at ``pos``."""

    type: str
    size: tuple
    rgba: tuple
    name: str = ""
    fromto: Optional[tuple] = None
    pos: Optional[tuple] = None


@dataclass(frozen=True)
class Joint:
    """A joint of a body: ``hinge`` (about ``axis``) or ``slide`` (along it), in the body's frame.

    ``range``: MuJoCo's limits (None: unlimited). ``travel``: how far the joint can move at all, where
    something else bounds it (the crank-slider loop bounds the slider; None: it turns freely or its
    ``range`` bounds it). ``armature``, ``stiffness`` (with springref 0) and ``damping`` are MuJoCo's.
    """

    name: str
    type: str
    axis: tuple
    range: Optional[tuple] = None
    travel: Optional[tuple] = None
    armature: Optional[float] = None
    stiffness: Optional[float] = None
    damping: Optional[float] = None

    @property
    def limits(self) -> Optional[tuple]:
        """The joint's reach (its range, else its travel), or None if it turns freely."""
        return self.range if self.range is not None else self.travel


@dataclass(frozen=True)
class Inertial:
    """Mass [kg] at ``pos`` with principal moments ``diaginertia`` [kg m^2] along the body's axes."""

    pos: tuple
    mass: float
    diaginertia: tuple


@dataclass(frozen=True)
class Site:
    name: str
    pos: tuple
    size: float


@dataclass(frozen=True)
class Body:
    """A body of the tree at ``pos`` in its parent (never rotated), moved by ``joints``."""

    name: str
    pos: tuple
    inertial: Inertial
    joints: tuple = ()
    geoms: tuple = ()
    sites: tuple = ()
    children: tuple = ()

    def walk(self):
        """(parent or None, body) of this body and all below it, parents first (depth first)."""
        stack = [(None, self)]
        while stack:
            parent, body = stack.pop(0)
            yield parent, body
            stack[0:0] = [(body, child) for child in body.children]


#: The leg's colours (left, right) and the shared ones, RGBA.
LEG_RGBA = {"left": (0.2, 0.4, 0.8, 1.0), "right": (0.8, 0.3, 0.2, 1.0)}
HOUSING_RGBA, ROD_RGBA, PISTON_RGBA = (0.6, 0.6, 0.6, 1.0), (0.9, 0.9, 0.2, 1.0), (0.3, 0.3, 0.3, 1.0)
TORSO_RGBA, NOSE_RGBA = (0.25, 0.25, 0.3, 1.0), (1.0, 1.0, 1.0, 1.0)
#: The crank link and the slider sit this far above the leg housing's plane (the foot back in it) [m].
LINK_HEIGHT = 0.012


def _rod_diag(mass: float, length: float, extra_z: float = 0.0) -> tuple:
    """Diagonal inertia of a thin rod along x, about its centre (plus ``extra_z`` about z)."""
    i = mass * length * length / 12.0
    return (max(i * 1e-2, 1e-9) + extra_z, max(i, 1e-9) + extra_z, max(i, 1e-9) + extra_z)


def leg_tree(design: RobotDesign, motors: MotorSet, side: str) -> Body:
    """One leg (the module's docstring), from its hip: bodies, joints, inertials and shapes."""
    leg, geo = design.leg, LegGeometry.from_design(design)
    s = SIDE_SIGN[side]
    hx, hy = design.hip_position(side)
    r, L, h = leg.crank_length, leg.rod_length, LINK_HEIGHT
    hip_armature, hip_extra = rotor_split(motors.hip)
    crank_armature, crank_extra = rotor_split(motors.crank)
    hi = leg.housing_yaw_inertia + hip_extra
    color = LEG_RGBA[side]
    piston_damping = leg.damping if leg.damper_on == "piston" else 0.0
    po = geo.piston_offset
    foot = Body(f"{side}_foot", (po, 0.0, -h), Inertial((0.0, 0.0, 0.0), leg.piston_mass, (1e-7, 1e-7, 1e-7)),
                joints=(Joint(f"{side}_piston", "slide", (1.0, 0.0, 0.0), range=(-leg.max_compression, 0.0),
                              stiffness=leg.stiffness, damping=piston_damping),),
                geoms=(Geom("capsule", (0.004,), PISTON_RGBA, fromto=(-po * 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)),
                       Geom("sphere", (0.01,), color, name=f"{side}_foot_geom")),
                sites=(Site(f"{side}_foot_site", (0.0, 0.0, 0.0), 0.005),))
    slider = Body(f"{side}_slider", (geo.slider_origin, 0.0, h),
                  Inertial((po / 2, 0.0, 0.0), leg.slider_mass, _rod_diag(leg.slider_mass, po)),
                  joints=(Joint(f"{side}_slider", "slide", (1.0, 0.0, 0.0), travel=(-2.0 * r, 0.0)),),
                  geoms=(Geom("capsule", (0.006,), color, fromto=(0.0, 0.0, 0.0, po * 0.6, 0.0, 0.0)),),
                  children=(foot,))
    rod = Body(f"{side}_rod", (r, 0.0, 0.0), Inertial((L / 2, 0.0, 0.0), leg.rod_mass, _rod_diag(leg.rod_mass, L)),
               joints=(Joint(f"{side}_rod_pivot", "hinge", (0.0, 0.0, s)),),
               geoms=(Geom("capsule", (0.003,), ROD_RGBA, fromto=(0.0, 0.0, 0.0, L, 0.0, 0.0)),))
    crank = Body(f"{side}_crank_link", (geo.crank_pivot, 0.0, h),
                 Inertial((r / 2, 0.0, 0.0), leg.crank_mass, _rod_diag(leg.crank_mass, r, crank_extra)),
                 joints=(Joint(f"{side}_crank", "hinge", (0.0, 0.0, s), armature=crank_armature),),
                 geoms=(Geom("capsule", (0.004,), color, fromto=(0.0, 0.0, 0.0, r, 0.0, 0.0)),),
                 children=(rod,))
    return Body(f"{side}_leg", (hx, hy, 0.0), Inertial((leg.housing_com, 0.0, 0.0), leg.housing_mass, (hi, hi, hi)),
                joints=(Joint(f"{side}_hip", "hinge", (0.0, 0.0, 1.0), armature=hip_armature),),
                geoms=(Geom("capsule", (0.008,), HOUSING_RGBA, name=f"{side}_housing",
                            fromto=(0.0, 0.0, 0.0, geo.crank_pivot + r + L, 0.0, 0.0)),),
                sites=(Site(f"{side}_hip_site", (0.0, 0.0, 0.0), 0.004),),
                children=(crank, slider))


def robot_tree(design: RobotDesign, motors: MotorSet) -> Body:
    """The whole robot: the torso (its planar root joints root_x, root_y, root_yaw) and the two legs."""
    body = design.body
    bx, by, bz = body.visual_size
    # Body inertia: yaw about the COM is the design value; the other two only keep MuJoCo happy.
    iz = body.yaw_inertia
    return Body("torso", (0.0, 0.0, 0.0), Inertial((0.0, 0.0, 0.0), body.mass, (iz / 2, iz / 2, iz)),
                joints=(Joint("root_x", "slide", (1.0, 0.0, 0.0)), Joint("root_y", "slide", (0.0, 1.0, 0.0)),
                        Joint("root_yaw", "hinge", (0.0, 0.0, 1.0))),
                geoms=(Geom("box", (bx / 2, by / 2, bz / 2), TORSO_RGBA, name="torso_box"),
                       Geom("sphere", (0.012,), NOSE_RGBA, name="nose", pos=(bx / 2, 0.0, bz / 2))),
                sites=(Site("com", (0.0, 0.0, 0.0), 0.006),),
                children=tuple(leg_tree(design, motors, side) for side in SIDES))


def _joint_xml(j: Joint) -> str:
    attrs = f'name="{j.name}" type="{j.type}" axis="{_vec(*j.axis)}"'
    if j.range is not None:
        attrs += f' limited="true" range="{_vec(*j.range)}"'
    if j.armature is not None:
        attrs += f' armature="{_f(j.armature)}"'
    if j.stiffness is not None:
        attrs += f' stiffness="{_f(j.stiffness)}" springref="0"'
    if j.damping is not None:
        attrs += f' damping="{_f(j.damping)}"'
    return f"<joint {attrs}/>"


def _geom_xml(g: Geom) -> str:
    attrs = (f'name="{g.name}" ' if g.name else "") + f'type="{g.type}" size="{_vec(*g.size)}"'
    if g.fromto is not None:
        attrs += f' fromto="{_vec(*g.fromto)}"'
    if g.pos is not None:
        attrs += f' pos="{_vec(*g.pos)}"'
    return f'<geom {attrs} rgba="{_vec(*g.rgba)}"/>'


def _body_xml(b: Body, indent: str, extra: tuple = ()) -> str:
    """A body's MJCF: joints, inertial, geoms, sites, ``extra`` lines, then its children."""
    i = b.inertial
    inner = indent + "  "
    lines = [f'{indent}<body name="{b.name}" pos="{_vec(*b.pos)}">']
    lines += [inner + _joint_xml(j) for j in b.joints]
    lines.append(f'{inner}<inertial pos="{_vec(*i.pos)}" mass="{_f(i.mass)}" diaginertia="{_vec(*i.diaginertia)}"/>')
    lines += [inner + _geom_xml(g) for g in b.geoms]
    lines += [f'{inner}<site name="{s.name}" pos="{_vec(*s.pos)}" size="{_f(s.size)}"/>' for s in b.sites]
    lines += [inner + e for e in extra]
    lines += [_body_xml(c, inner) for c in b.children]
    lines.append(f"{indent}</body>")
    return "\n".join(lines)


def _leg_constraints_xml(design: RobotDesign, side: str) -> tuple:
    """(equalities, tendon) of one leg: the crank-slider loop, the foot pin, the hip-to-foot damper."""
    L, tc = design.leg.rod_length, design.numerics.constraint_timeconst
    return f"""
    <connect name="{side}_rod_loop" body1="{side}_rod" body2="{side}_slider" anchor="{_vec(L, 0, 0)}"
             solref="{_vec(tc, 1)}"/>
    <connect name="{side}_foot_pin" body1="{side}_foot" anchor="0 0 0" active="false" solref="{_vec(tc, 1)}"/>""", f"""
    <spatial name="{side}_leg_damper" damping="0" width="0.001" rgba="0 0 0 0">
      <site site="{side}_hip_site"/>
      <site site="{side}_foot_site"/>
    </spatial>"""


def build_mjcf(design: RobotDesign, motors: MotorSet) -> str:
    """The MJCF string of the robot for ``design`` and ``motors``."""
    # Planar world: gravity is its in-plane part only (zero on level ground; the casters carry the rest).
    gx, gy = design.terrain.plane_gravity(design.casters.gravity)
    equalities, tendons = zip(*(_leg_constraints_xml(design, side) for side in SIDES))
    torso = _body_xml(robot_tree(design, motors), "    ",
                      extra=('<camera name="track" mode="trackcom" pos="0 -0.35 0.55" xyaxes="1 0 0 0 0.85 0.53"/>',))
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
{torso}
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
