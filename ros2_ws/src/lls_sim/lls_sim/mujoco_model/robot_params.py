"""The design parameters of the distributed-mass robot, in one place.

Everything the MuJoCo model is built from (paper II-B, II-C, IV-A, V-B) lives
in :class:`RobotDesign`: the body, the two legs (crank-slider, piston, spring,
damper), the hip (COP) location, the caster friction and the numerical
settings.  The MJCF is generated from it (:mod:`.mjcf_builder`) and the
rigid-body LLS model reads the same values through :meth:`RobotDesign.to_lls_params`.

Frames: the design is written in the body frame of REP-103 (x forward, y
left, z up).  The hips are mirror images: the left hip at
(x, y) = (hip_fore_aft, +hip_lateral), the right one at (hip_fore_aft, -hip_lateral).
In the paper's notation (:mod:`lls_control.conventions`) this is
(d1, d2) = (+-hip_lateral, hip_fore_aft).

Every ``validate`` raises :class:`ValueError` naming the offending parameter
and its allowed range.  SI units, radians.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from lls_control.conventions import paper_to_ros
from lls_description.encoders import EncoderParams
from lls_description.leg_geometry import LegGeometry
from lls_description.robot_file import ROBOT_FILE

from .sensors import GyroParams


def _require(ok: bool, name: str, value: Any, allowed: str) -> None:
    if not ok:
        raise ValueError(f"{name} = {value!r} is invalid: must be {allowed}")


def _positive(name: str, value: float) -> None:
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0,
             name, value, "a finite number > 0")


def _non_negative(name: str, value: float) -> None:
    _require(isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0,
             name, value, "a finite number >= 0")


@dataclass(frozen=True)
class BodyParams:
    """The rigid body (chassis + electronics + hip motors), paper IV-A and V-B.

    ``mass`` is what is left of the total once the legs are counted (see
    :meth:`RobotDesign.total_mass`); ``yaw_inertia`` is about the COM, about z.
    The envelope is the 40 x 15 x 20 cm volume of V-B: lateral (y) x
    fore-aft (x) x height (z); the COPs must lie inside its footprint.
    """

    mass: float = 1.5 - 2 * 0.010
    yaw_inertia: float = 0.00894
    envelope_lateral: float = 0.40
    envelope_fore_aft: float = 0.15
    envelope_height: float = 0.20
    #: Visual box (x, y, z full sizes); only used for rendering.
    visual_size: tuple[float, float, float] = (0.15, 0.13, 0.06)

    def validate(self) -> None:
        _positive("body.mass", self.mass)
        _positive("body.yaw_inertia", self.yaw_inertia)
        _positive("body.envelope_lateral", self.envelope_lateral)
        _positive("body.envelope_fore_aft", self.envelope_fore_aft)
        _positive("body.envelope_height", self.envelope_height)


@dataclass(frozen=True)
class LegParams:
    """One leg of Fig. 3: hip joint, crank-slider, piston with spring || damper, foot.

    Along the leg axis (from the hip towards the foot): the crank pivot at
    ``crank_pivot_offset``; the crank of length ``crank_length`` (l_dev of
    eq. 1); the connecting rod of length ``rod_length``; the slider; the piston,
    free to compress against the spring ``stiffness`` (k) and the damper
    ``damping`` (c) in parallel; the foot at its end.  The piston offset is
    chosen so that the uncompressed leg has length ``rest_length`` (l0) when
    the crank is perpendicular to the slider (crank angle pi/2), see
    :mod:`.crank_slider`.
    """

    rest_length: float = field(default_factory=lambda: LegGeometry.of_robot().rest_length)
    crank_length: float = field(default_factory=lambda: LegGeometry.of_robot().crank_length)
    rod_length: float = field(default_factory=lambda: LegGeometry.of_robot().rod_length)
    crank_pivot_offset: float = 0.02
    stiffness: float = 315.0
    damping: float = 1.0
    max_compression: float = 0.06
    #: Where the damper acts: "total" = on the hip-to-foot distance rate, in stance only
    #: (the rigid-body model's adopted convention, lls_sim.rigid_body.params); "piston" =
    #: across the spring (Fig. 3 taken literally: the rate of the piston's compression).
    damper_on: str = "total"
    #: Leg housing (tube, crank bearing); COM along the leg axis.  The legs are "as light as
    #: possible with a low moment of inertia" (II-B): 10 g each; heavier legs destabilise the
    #: gait through the swing leg's reaction on the body (docs/mujoco_model.md).  The crank
    #: motor's mass is counted in the body (mounted at the hip), its rotor on the crank joint.
    housing_mass: float = 0.005
    housing_com: float = 0.02
    housing_yaw_inertia: float = 4.0e-6
    crank_mass: float = 0.0008
    rod_mass: float = 0.0006
    slider_mass: float = 0.0016
    #: Piston + foot (claws, torsional foot spring): the mass that is pinned in stance.
    piston_mass: float = 0.002

    @property
    def mass(self) -> float:
        return self.housing_mass + self.crank_mass + self.rod_mass + self.slider_mass + self.piston_mass

    def validate(self) -> None:
        for name in ("rest_length", "crank_length", "rod_length", "crank_pivot_offset",
                     "max_compression", "housing_mass", "housing_yaw_inertia", "crank_mass",
                     "rod_mass", "slider_mass", "piston_mass"):
            _positive(f"leg.{name}", getattr(self, name))
        _positive("leg.stiffness", self.stiffness)
        _non_negative("leg.damping", self.damping)
        _non_negative("leg.housing_com", self.housing_com)
        _require(self.damper_on in ("total", "piston"), "leg.damper_on", self.damper_on,
                 "'total' or 'piston'")
        _require(self.crank_length < self.rod_length / 1.5, "leg.crank_length", self.crank_length,
                 f"< leg.rod_length / 1.5 = {self.rod_length / 1.5:.4g} m (a crank longer than its "
                 "rod cannot turn; the 1.5 margin keeps the transmission angle usable)")
        reach = self.crank_pivot_offset + math.sqrt(self.rod_length ** 2 - self.crank_length ** 2)
        _require(reach < self.rest_length, "leg.rest_length", self.rest_length,
                 f"> crank_pivot_offset + sqrt(rod^2 - crank^2) = {reach:.4g} m (room for the piston)")
        _require(self.max_compression < self.rest_length - self.crank_length,
                 "leg.max_compression", self.max_compression,
                 f"< rest_length - crank_length = {self.rest_length - self.crank_length:.4g} m")


@dataclass(frozen=True)
class HipParams:
    """Hip (COP) location in the body frame, paper II-C (the design file's, lls_description)."""

    lateral: float = field(default_factory=lambda: LegGeometry.of_robot().hip_lateral)
    fore_aft: float = field(default_factory=lambda: LegGeometry.of_robot().hip_fore_aft)

    def validate(self, body: BodyParams) -> None:
        _require(math.isfinite(self.lateral) and 0.0 < self.lateral <= body.envelope_lateral / 2,
                 "hips.lateral", self.lateral,
                 f"in (0, envelope_lateral/2 = {body.envelope_lateral / 2:.4g}] m (COP inside the body)")
        _require(math.isfinite(self.fore_aft) and abs(self.fore_aft) <= body.envelope_fore_aft / 2,
                 "hips.fore_aft", self.fore_aft,
                 f"in [-{body.envelope_fore_aft / 2:.4g}, {body.envelope_fore_aft / 2:.4g}] m "
                 "(COP inside the body envelope)")


@dataclass(frozen=True)
class CasterParams:
    """Ball-bearing casters under the body (paper V-B), an uncharacterised friction.

    Modelled as regularised Coulomb friction on the COM velocity,
    F = -mu m g v / max(|v|, regularisation_speed), plus a yaw friction torque
    mu m g * yaw_radius on the yaw rate the same way.
    """

    friction_coefficient: float = 0.001
    gravity: float = 9.81
    regularisation_speed: float = 0.01
    yaw_radius: float = 0.05

    def validate(self) -> None:
        _require(math.isfinite(self.friction_coefficient) and 0.0 <= self.friction_coefficient <= 1.0,
                 "casters.friction_coefficient", self.friction_coefficient, "in [0, 1]")
        _positive("casters.gravity", self.gravity)
        _positive("casters.regularisation_speed", self.regularisation_speed)
        _non_negative("casters.yaw_radius", self.yaw_radius)


@dataclass(frozen=True)
class TerrainParams:
    """The running plane: tilted by ``incline`` [rad] in [-pi/2, pi/2] (0: level); ``heading`` [rad]:
    the robot's starting direction (+x of the world) from the uphill fall line, counter-clockwise
    (0: uphill, pi: downhill, pi/2: across). Gravity's in-plane part, g sin(incline) down the fall
    line, acts on every body; its normal part g cos(incline) loads the casters (docs/slopes.md)."""

    incline: float = 0.0
    heading: float = 0.0

    def validate(self) -> None:
        _require(isinstance(self.incline, (int, float)) and -math.pi / 2 <= self.incline <= math.pi / 2,
                 "terrain.incline", self.incline, "in [-pi/2, pi/2] rad ([-90, 90] deg)")
        _require(isinstance(self.heading, (int, float)) and math.isfinite(self.heading),
                 "terrain.heading", self.heading, "a finite angle [rad]")

    @property
    def level(self) -> bool:
        return self.incline == 0.0

    def plane(self, g: float):
        """The same plane for the rigid-body model (:class:`lls_sim.rigid_body.incline.Incline`), gravity g."""
        from lls_sim.rigid_body.incline import Incline

        return Incline(self.incline, self.heading, g)

    def plane_gravity(self, g: float) -> tuple[float, float]:
        """In-plane gravity (x, y) in the MuJoCo world (REP-103: x the starting direction, y left) [m/s^2]:
        the rigid-body model's, which is in the paper frame (x right, y the starting direction)."""
        x, y = paper_to_ros(*self.plane(g).plane_gravity())
        return x + 0.0, y + 0.0              # + 0.0: no "-0" in the MJCF


@dataclass(frozen=True)
class ClawParams:
    """The claws of the feet (paper V-C: "bottom claws ... pointed in one direction for gripping the
    ground"): ``grip_force`` [N] is the largest in-plane force a planted foot holds, in any direction
    (the direction of the claws is not modelled). Beyond it the foot slips, and the stance is lost
    (:class:`.foot_pin.ClawGrip`). The paper gives no figure: the default is the robot's weight, 1.5 kg
    x 9.81 m/s^2, what one foot must hold at the issue's other end, a robot hanging on a vertical
    wall. Set it from a pull test of the real foot on the real floor; ``.inf`` is an unbreakable pin."""

    grip_force: float = 14.7

    def validate(self) -> None:
        _require(isinstance(self.grip_force, (int, float)) and self.grip_force > 0.0
                 and not math.isnan(self.grip_force), "claws.grip_force", self.grip_force,
                 "a number > 0 [N] (.inf: the foot never slips)")


@dataclass(frozen=True)
class NumericsParams:
    """Physics step and constraint softness (MuJoCo ``solref`` time constants)."""

    physics_dt: float = 0.0005
    control_dt: float = 0.001
    #: Time constant of the foot pin and of the crank-slider loop [s], damping ratio 1.
    constraint_timeconst: float = 0.002

    def validate(self) -> None:
        _positive("numerics.physics_dt", self.physics_dt)
        _positive("numerics.control_dt", self.control_dt)
        ratio = self.control_dt / self.physics_dt
        _require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1, "numerics.control_dt",
                 self.control_dt, f"an integer multiple of physics_dt = {self.physics_dt}")
        _require(self.constraint_timeconst >= 2 * self.physics_dt, "numerics.constraint_timeconst",
                 self.constraint_timeconst, f">= 2 * physics_dt = {2 * self.physics_dt} s (MuJoCo stability)")


@dataclass(frozen=True)
class RobotDesign:
    """The whole robot.  Defaults are the paper's values (IV-A, II-C, V-B)."""

    body: BodyParams = field(default_factory=BodyParams)
    leg: LegParams = field(default_factory=LegParams)
    hips: HipParams = field(default_factory=HipParams)
    casters: CasterParams = field(default_factory=CasterParams)
    numerics: NumericsParams = field(default_factory=NumericsParams)
    gyro: GyroParams = field(default_factory=GyroParams)
    encoders: EncoderParams = field(default_factory=EncoderParams.of_robot)
    terrain: TerrainParams = field(default_factory=TerrainParams)
    claws: ClawParams = field(default_factory=ClawParams)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        self.body.validate()
        self.leg.validate()
        self.hips.validate(self.body)
        self.casters.validate()
        self.numerics.validate()
        self.gyro.validate()
        self.terrain.validate()
        self.claws.validate()

    @property
    def total_mass(self) -> float:
        """Body + both legs [kg] (the LLS point mass m)."""
        return self.body.mass + 2.0 * self.leg.mass

    def hip_position(self, side: str) -> tuple[float, float]:
        """Hip (COP) in the REP-103 body frame (x forward, y left)."""
        if side == "left":
            return self.hips.fore_aft, self.hips.lateral
        if side == "right":
            return self.hips.fore_aft, -self.hips.lateral
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")

    def replace(self, **sections: Mapping[str, Any]) -> "RobotDesign":
        """A copy with some fields of some sections changed, e.g. ``replace(leg={'damping': 0})``."""
        changes = {}
        for section, values in sections.items():
            current = getattr(self, section)
            changes[section] = dataclasses.replace(current, **dict(values))
        return dataclasses.replace(self, **changes)

    def leg_geometry(self) -> LegGeometry:
        """The leg kinematics the host's odometry uses (lls_description.leg_geometry.LegGeometry)."""
        return LegGeometry(self.leg.rest_length, self.leg.crank_length, self.leg.rod_length,
                           self.hips.fore_aft, self.hips.lateral)

    # --- the rigid-body model reads the same values -----------------------------------
    def to_lls_params(self):
        """The rigid-body :class:`lls_sim.rigid_body.params.LLSParams` with this design's values.

        m = total mass, I = body yaw inertia, k, c, l0, l_dev, (d1, d2) = (hip
        lateral, hip fore-aft).  Fields of LLSParams not listed here keep their
        defaults.
        """
        from lls_sim.rigid_body.params import LLSParams  # the rigid-body issue's module

        values = {
            "m": self.total_mass, "mass": self.total_mass,
            "I": self.body.yaw_inertia, "inertia": self.body.yaw_inertia,
            "k": self.leg.stiffness, "c": self.leg.damping,
            "l0": self.leg.rest_length, "l_dev": self.leg.crank_length,
            "d1": self.hips.lateral, "d2": self.hips.fore_aft,
        }
        names = {f.name for f in dataclasses.fields(LLSParams)}
        return LLSParams(**{k: v for k, v in values.items() if k in names})

    # --- YAML ----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RobotDesign":
        sections = {f.name: f.type for f in dataclasses.fields(cls)}
        unknown = set(data) - set(sections)
        if unknown:
            raise ValueError(f"unknown robot design section(s) {sorted(unknown)}; allowed {sorted(sections)}")
        classes = {"body": BodyParams, "leg": LegParams, "hips": HipParams,
                   "casters": CasterParams, "numerics": NumericsParams, "gyro": GyroParams,
                   "encoders": EncoderParams, "terrain": TerrainParams, "claws": ClawParams}
        kwargs = {}
        for name, values in data.items():
            klass = classes[name]
            allowed = {f.name for f in dataclasses.fields(klass)}
            bad = set(values or {}) - allowed
            if bad:
                raise ValueError(f"unknown parameter(s) {sorted(bad)} in section '{name}'; allowed {sorted(allowed)}")
            vals = dict(values or {})
            if "damper_on" in vals:
                vals["damper_on"] = str(vals["damper_on"])
            if "visual_size" in vals:
                vals["visual_size"] = tuple(float(v) for v in vals["visual_size"])
            kwargs[name] = klass(**vals)
        return cls(**kwargs)

    @classmethod
    def from_yaml(cls, path) -> "RobotDesign":
        with Path(path).open() as fh:
            data = yaml.load(fh, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)) or {}
        return cls.from_dict(data.get("robot", data))

    def to_yaml(self, path) -> None:
        data = self.to_dict()
        data["body"]["visual_size"] = list(data["body"]["visual_size"])
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with Path(path).open("w") as fh:
            yaml.safe_dump({"robot": data}, fh, sort_keys=False)


def load_design(path=None) -> RobotDesign:
    """The design from ``path``, else the robot's own (lls_description's robot.yaml)."""
    return RobotDesign.from_yaml(path or ROBOT_FILE)
