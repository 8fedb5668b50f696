"""The board firmware's host build (liblls_firmware.so), loaded with ctypes.

The structures below mirror ``firmware/include/lls_fw/*.h`` field for field;
:func:`load` checks each one's size against the library's own
(``lls_abi_size``), so a header changed without its mirror fails at load with
the structure's name, not with wrong numbers.

Where the library is: ``$LLS_FIRMWARE_LIB`` if set (a build of your own),
else ``lib/liblls_firmware.so`` under the ``lls_board`` package's install
prefix (the ament index; ``scripts/setup.sh`` builds it with colcon).
"""
from __future__ import annotations

import ctypes
import functools
import os
from pathlib import Path

LIBRARY_NAME = "liblls_firmware.so"
NUM_JOINTS = 4
NUM_SIDES = 2
PLAN_RESULT_COUNT = 11

c_double, c_uint8, c_uint32, c_int64 = ctypes.c_double, ctypes.c_uint8, ctypes.c_uint32, ctypes.c_int64


class CrankTiming(ctypes.Structure):
    _fields_ = [("min_reset_time", c_double), ("reset_profile", c_uint8), ("adapt_stance_time", c_uint8),
                ("stance_time_weight", c_double)]


class SwingTiming(ctypes.Structure):
    _fields_ = [("min_recirculation_time", c_double), ("adapt_stance_time", c_uint8),
                ("stance_time_weight", c_double)]


class ServoConfigC(ctypes.Structure):
    _fields_ = [("l0", c_double), ("l_dev", c_double), ("step_period", c_double), ("crank", CrankTiming),
                ("swing", SwingTiming), ("debounce_samples", c_uint32)]


class StancePlanC(ctypes.Structure):
    _fields_ = [("side", c_uint8), ("step_index", c_int64)] + [
        (name, c_double) for name in ("omega", "crank_phase_td", "kp", "kd", "reset_fraction", "yaw_kp", "yaw_kd",
                                      "yaw_td", "yaw_rate_td", "stance_time", "course")]


class SwingPlanC(ctypes.Structure):
    _fields_ = [("side", c_uint8), ("step_index", c_int64)] + [
        (name, c_double) for name in ("hip_target", "kp", "kd", "inertia_feedforward", "recirculation_fraction")]


class ServoInputC(ctypes.Structure):
    _fields_ = [("time", c_double), ("position", c_double * NUM_JOINTS), ("contact", c_uint8 * NUM_SIDES),
                ("has_yaw_rate", c_uint8), ("yaw_rate", c_double)]


class LegEventC(ctypes.Structure):
    _fields_ = [("kind", c_uint8), ("side", c_uint8), ("has_yaw", c_uint8), ("time", c_double),
                ("hip_angle", c_double), ("crank_angle", c_double), ("yaw", c_double), ("step_index", c_int64)]


class JointSetpointC(ctypes.Structure):
    _fields_ = [(name, c_double) for name in ("position", "velocity", "effort", "kp", "kd")]


class ServoCountersC(ctypes.Structure):
    _fields_ = [("plans_loaded", c_uint32), ("plans_repeated", c_uint32), ("stance_plans_late", c_uint32),
                ("swing_plans_late", c_uint32), ("plans_rejected", c_uint32 * PLAN_RESULT_COUNT)]


#: (lls_abi_struct index, mirror); the servo itself is opaque here (its size is asked for).
MIRRORS = ((0, ServoConfigC), (1, StancePlanC), (2, SwingPlanC), (3, ServoInputC), (4, LegEventC),
           (5, JointSetpointC), (6, ServoCountersC))
ABI_SERVO = 7

_P = ctypes.POINTER


def library_path() -> Path:
    """Where the host build of the firmware is (see the module's docstring)."""
    override = os.environ.get("LLS_FIRMWARE_LIB")
    if override:
        return Path(override)
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = get_package_prefix("lls_board")
    except PackageNotFoundError:
        raise FileNotFoundError("the lls_board package is not in the ament index: run scripts/setup.sh, then "
                                "source scripts/env.sh (or set LLS_FIRMWARE_LIB to a built liblls_firmware.so)"
                                ) from None
    return Path(prefix) / "lib" / LIBRARY_NAME


def _declare(lib: ctypes.CDLL) -> None:
    servo = ctypes.c_void_p
    signatures = {
        "lls_abi_size": (c_uint32, [c_uint32]),
        "lls_servo_config_check": (ctypes.c_int, [_P(ServoConfigC)]),
        "lls_stance_plan_check": (ctypes.c_int, [_P(StancePlanC), c_int64]),
        "lls_swing_plan_check": (ctypes.c_int, [_P(SwingPlanC), c_int64]),
        "lls_servo_init": (ctypes.c_int, [servo, _P(ServoConfigC), _P(ServoInputC), _P(StancePlanC),
                                          _P(SwingPlanC)]),
        "lls_servo_load_stance": (ctypes.c_int, [servo, _P(StancePlanC), c_double]),
        "lls_servo_load_swing": (ctypes.c_int, [servo, _P(SwingPlanC), c_double]),
        "lls_servo_sense": (c_uint32, [servo, _P(ServoInputC), _P(LegEventC)]),
        "lls_servo_command": (None, [servo, c_double, _P(JointSetpointC)]),
        "lls_servo_step_index": (c_int64, [servo]),
        "lls_servo_contact": (c_uint8, [servo, ctypes.c_uint]),
        "lls_servo_in_stance": (c_uint8, [servo, ctypes.c_uint]),
        "lls_servo_stance_plan": (_P(StancePlanC), [servo, ctypes.c_uint]),
        "lls_servo_swing_plan": (_P(SwingPlanC), [servo, ctypes.c_uint]),
        "lls_servo_get_counters": (_P(ServoCountersC), [servo]),
        "lls_impedance_torque": (c_double, [_P(JointSetpointC), c_double, c_double, c_double]),
    }
    declare(lib, signatures)


def declare(lib: ctypes.CDLL, signatures: dict) -> None:
    """Set each named function's (restype, argtypes) from ``signatures`` (the bindings of this package and
    of lls_plant)."""
    for name, (restype, argtypes) in signatures.items():
        function = getattr(lib, name)
        function.restype, function.argtypes = restype, argtypes


def check_mirrors(path: Path, mirrors, size_of, binding: str) -> None:
    """ImportError naming the first mirror (abi index, ctypes.Structure) whose size differs from the
    library's ``size_of(index)``: ``binding`` and the C headers disagree."""
    for index, mirror in mirrors:
        size = size_of(index)
        if size != ctypes.sizeof(mirror):
            raise ImportError(f"{path}: {mirror.__name__} is {ctypes.sizeof(mirror)} bytes here and {size} in the "
                              f"library: {binding} and the C headers disagree (rebuild, or update the mirror)")


@functools.lru_cache(maxsize=None)
def load() -> ctypes.CDLL:
    """The firmware library, loaded once per process, its layouts checked."""
    path = library_path()
    if not path.is_file():
        raise FileNotFoundError(f"no firmware library at {path}: run scripts/setup.sh (it builds lls_board)")
    lib = ctypes.CDLL(str(path))
    _declare(lib)
    check_mirrors(path, MIRRORS, lib.lls_abi_size, "lls_board/firmware_library.py")
    return lib


def servo_size(lib: ctypes.CDLL) -> int:
    """sizeof(lls_servo) in bytes, for a caller-owned buffer."""
    return int(lib.lls_abi_size(ABI_SERVO))
