"""DC motor + planetary gearhead + drive board model (paper V-A, V-D, Fig. 10).

A brushed DC motor driven by an H-bridge with supply voltage V and current
limit I_max (the paper's boards: 40 V, 12 A).  With motor speed w_m, the
winding current that the drive can push is bounded by

    (-V - k_e w_m) / R  <=  i  <=  (V - k_e w_m) / R,     |i| <= I_max

(k_e = k_t in SI units).  Through a gearhead of ratio N and efficiency eta
the joint (output) torque is tau = N eta k_t i and the joint speed w = w_m / N.
The efficiency is applied in both directions (a conservative simplification:
back-driven, the real losses help).  The reflected rotor + gearhead inertia
N^2 (J_rotor + J_gear) is added to the joint as MuJoCo ``armature``.

The continuous operating region of the datasheet is |tau_m| <= nominal torque
(max. continuous torque) and speed <= the gearhead's max. continuous input speed
(and the motor's max. permissible speed).  Datasheet values are read from
``lls_description/motors.yaml``; see there for part numbers and sources.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


def _check_positive(owner: str, obj) -> None:
    for f in fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{owner}.{f.name} = {value!r} is invalid: must be a finite number > 0")


@dataclass(frozen=True)
class DCMotor:
    """Datasheet values of a brushed DC motor, SI units (torques N m, speeds rpm as named)."""

    name: str
    part_number: str
    nominal_voltage: float
    no_load_speed_rpm: float
    no_load_current: float
    nominal_speed_rpm: float
    nominal_torque: float          # max. continuous torque [N m]
    nominal_current: float         # max. continuous current [A]
    stall_torque: float
    stall_current: float
    terminal_resistance: float     # [ohm]
    torque_constant: float         # [N m / A]
    speed_constant_rpm_per_v: float
    rotor_inertia: float           # [kg m^2]
    max_speed_rpm: float           # max. permissible speed
    mass: float                    # [kg]

    def __post_init__(self) -> None:
        _check_positive(f"motor {self.name}", self)


@dataclass(frozen=True)
class Gearhead:
    """Datasheet values of a planetary gearhead."""

    name: str
    part_number: str
    ratio: float                   # absolute reduction
    efficiency: float              # max. efficiency, in (0, 1]
    max_continuous_torque: float   # at the output [N m]
    max_intermittent_torque: float
    max_input_speed_rpm: float     # max. continuous input speed
    inertia: float                 # referred to the input [kg m^2]
    mass: float

    def __post_init__(self) -> None:
        _check_positive(f"gearhead {self.name}", self)
        if self.efficiency > 1.0:
            raise ValueError(f"gearhead {self.name}.efficiency = {self.efficiency} must be in (0, 1]")


@dataclass(frozen=True)
class DriveLimits:
    """The motor board (paper V-D): supply voltage [V] and current limit [A]."""

    voltage: float = 40.0
    current: float = 12.0

    def __post_init__(self) -> None:
        _check_positive("drive", self)


def drive_current_limits(joint_speed, ratio, torque_constant, resistance, voltage, current_limit):
    """(i_min, i_max) [A]: (+-V - k_e N w) / R, clipped to +-I_max.

    Works on floats (the sim's per-period path: plain arithmetic) and on arrays (one entry per joint).
    """
    lower, upper = (max, min) if isinstance(joint_speed, (int, float)) else (np.maximum, np.minimum)
    back_emf = torque_constant * ratio * joint_speed
    i_max = upper(current_limit, (voltage - back_emf) / resistance)
    i_min = lower(-current_limit, (-voltage - back_emf) / resistance)
    return i_min, i_max


class MotorArray:
    """Several geared motors evaluated together (the sim's per-substep torque saturation)."""

    def __init__(self, motors):
        self.motors = tuple(motors)
        self._ratio = np.array([m.ratio for m in self.motors])
        self._kt = np.array([m.motor.torque_constant for m in self.motors])
        self._r = np.array([m.motor.terminal_resistance for m in self.motors])
        self._v = np.array([m.drive.voltage for m in self.motors])
        self._i = np.array([m.drive.current for m in self.motors])
        self._gain = np.array([m.torque_gain for m in self.motors])
        self._per_joint = tuple(zip(*(a.tolist() for a in (self._ratio, self._kt, self._r, self._v, self._i,
                                                           self._gain))))

    def torque_limits(self, joint_speed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) joint torque [N m] the drives can give at ``joint_speed`` (lo <= hi)."""
        i_min, i_max = drive_current_limits(joint_speed, self._ratio, self._kt, self._r, self._v, self._i)
        lo = self._gain * i_min
        return lo, np.maximum(lo, self._gain * i_max, out=i_max)

    def joint_torque_limits(self, i: int, joint_speed: float) -> tuple[float, float]:
        """(lo, hi) [N m] of joint ``i`` alone at ``joint_speed`` [rad/s], in plain floats (the 1 kHz path)."""
        ratio, kt, r, v, current, gain = self._per_joint[i]
        i_min, i_max = drive_current_limits(joint_speed, ratio, kt, r, v, current)
        lo = gain * i_min
        return lo, max(lo, gain * i_max)

    def saturate(self, joint_torque: np.ndarray, joint_speed: np.ndarray) -> np.ndarray:
        lo, hi = self.torque_limits(joint_speed)
        return np.minimum(np.maximum(joint_torque, lo), hi)

    def current(self, joint_torque: np.ndarray) -> np.ndarray:
        return joint_torque / self._gain


@dataclass(frozen=True)
class GearedMotor:
    """Motor + gearhead + drive, seen from the joint (gearhead output)."""

    motor: DCMotor
    gearhead: Gearhead
    drive: DriveLimits = DriveLimits()

    @property
    def ratio(self) -> float:
        return self.gearhead.ratio

    @property
    def reflected_inertia(self) -> float:
        """N^2 (J_rotor + J_gear) [kg m^2], the joint armature."""
        return self.ratio ** 2 * (self.motor.rotor_inertia + self.gearhead.inertia)

    @property
    def torque_gain(self) -> float:
        """Joint torque per winding current, N eta k_t [N m / A]."""
        return self.ratio * self.gearhead.efficiency * self.motor.torque_constant

    def motor_speed(self, joint_speed):
        """Motor shaft speed [rad/s] from joint speed [rad/s]."""
        return np.asarray(joint_speed) * self.ratio

    def motor_torque(self, joint_torque):
        """Motor shaft torque [N m] that produces ``joint_torque`` at the output."""
        return np.asarray(joint_torque) / (self.ratio * self.gearhead.efficiency)

    def current(self, joint_torque):
        """Winding current [A] for a joint torque."""
        return self.motor_torque(joint_torque) / self.motor.torque_constant

    def current_limits(self, joint_speed):
        """(i_min, i_max) [A] the drive can deliver at this joint speed (voltage and current limits)."""
        return drive_current_limits(joint_speed, self.ratio, self.motor.torque_constant,
                                    self.motor.terminal_resistance, self.drive.voltage, self.drive.current)

    def torque_limits(self, joint_speed):
        """(tau_min, tau_max) [N m] at the joint for a joint speed [rad/s]."""
        i_min, i_max = self.current_limits(joint_speed)
        g = self.torque_gain
        return g * i_min, g * i_max

    def saturate(self, joint_torque, joint_speed):
        """The joint torque the drive actually delivers (clipped to the envelope)."""
        lo, hi = self.torque_limits(joint_speed)
        return np.clip(joint_torque, lo, np.maximum(lo, hi))

    # --- datasheet regions at the motor shaft (Fig. 10) -------------------------------
    def continuous_torque(self) -> float:
        """Max. continuous motor torque [N m] (thermal), also limited by the gearhead."""
        gear_limit = self.gearhead.max_continuous_torque / (self.ratio * self.gearhead.efficiency)
        return min(self.motor.nominal_torque, gear_limit)

    def continuous_speed_rpm(self) -> float:
        """Max. continuous motor speed [rpm]: gearhead input and motor limits."""
        return min(self.gearhead.max_input_speed_rpm, self.motor.max_speed_rpm)

    def envelope_curve(self, voltage: float | None = None, n: int = 50):
        """(torque [N m], speed [rpm]) of the motor's speed-torque line at ``voltage``, current-limited."""
        v = self.drive.voltage if voltage is None else voltage
        kt, r = self.motor.torque_constant, self.motor.terminal_resistance
        torque = np.linspace(0.0, kt * min(self.drive.current, v / r), n)
        speed = (v - r * torque / kt) / kt * RPM_PER_RAD_S
        return torque, np.maximum(speed, 0.0)


@dataclass(frozen=True)
class MotorSet:
    """The two actuators of a leg: the crank motor and the hip (COP) motor."""

    crank: GearedMotor
    hip: GearedMotor

    def for_joint(self, joint_name: str) -> GearedMotor:
        if joint_name.endswith("_crank"):
            return self.crank
        if joint_name.endswith("_hip"):
            return self.hip
        raise ValueError(f"no motor for joint {joint_name!r} (expected '*_hip' or '*_crank')")


def _from_mapping(klass, data: Mapping[str, Any], where: str):
    allowed = {f.name for f in fields(klass)}
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {sorted(unknown)}; allowed {sorted(allowed)}")
    missing = allowed - set(data)
    if missing and klass is not DriveLimits:
        raise ValueError(f"{where}: missing key(s) {sorted(missing)}")
    values = {k: (str(v) if k in ("name", "part_number") else float(v)) for k, v in data.items()}
    return klass(**values)


def motors_from_dict(data: Mapping[str, Any]) -> MotorSet:
    """Build the motor set from the ``motors.yaml`` structure (see that file)."""
    drive = _from_mapping(DriveLimits, data.get("drive", {}), "drive")
    actuators = {}
    for role in ("crank", "hip"):
        if role not in data:
            raise ValueError(f"motors file: missing actuator '{role}'")
        entry = data[role]
        motor = _from_mapping(DCMotor, entry["motor"], f"{role}.motor")
        gear = _from_mapping(Gearhead, entry["gearhead"], f"{role}.gearhead")
        actuators[role] = GearedMotor(motor, gear, drive)
    return MotorSet(**actuators)


def default_motors_path() -> Path:
    """The robot's motors: motors.yaml, installed with this package."""
    return Path(__file__).resolve().parent / "motors.yaml"


def load_motors(path=None) -> MotorSet:
    """Motor set from ``path`` (default: the robot's, lls_description/motors.yaml)."""
    path = Path(path) if path is not None else default_motors_path()
    with path.open() as fh:
        # libyaml's safe loader where PyYAML has it: the same data, a tenth of the time (each RobotSim loads it)
        return motors_from_dict(yaml.load(fh, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)))
