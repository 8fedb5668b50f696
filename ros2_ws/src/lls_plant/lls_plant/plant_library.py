"""liblls_plant.so (the plant's period and the closed loop in C), loaded with ctypes.

The structures mirror ``include/lls_plant/*.h``; :func:`load` checks their
sizes against the library's (``lls_plant_abi_size``). The library is
``$LLS_PLANT_LIB`` if set, else ``lib/liblls_plant.so`` under the package's
install prefix (the ament index).
"""
from __future__ import annotations

import ctypes
import functools
import os
from pathlib import Path

from lls_board import firmware_library as fw

LIBRARY_NAME = "liblls_plant.so"
JOINTS = 4
TRANSITIONS = 64
NO_STANCE = -1
#: lls_loop_status
STOP, EVENTS, GYRO, CHECK = 0, 1, 2, 3

c_double, c_uint8, c_int32, c_uint32, c_int64 = (ctypes.c_double, ctypes.c_uint8, ctypes.c_int32, ctypes.c_uint32,
                                                 ctypes.c_int64)


class Drive(ctypes.Structure):
    _fields_ = [(name, c_double) for name in ("ratio", "torque_constant", "resistance", "voltage", "current",
                                              "torque_gain")]


class PlantConfig(ctypes.Structure):
    _fields_ = [("qpos_adr", c_int32 * JOINTS), ("dof_adr", c_int32 * JOINTS), ("root_qpos_adr", c_int32 * 3),
                ("root_dof_adr", c_int32 * 3), ("pin_eq", c_int32 * 2), ("foot_body", c_int32 * 2),
                ("piston_qpos_adr", c_int32 * 2), ("damper_tendon", c_int32 * 2), ("torso_body", c_int32),
                ("substeps", c_int32), ("damper_on_stance_only", c_uint8)] + [
        (name, c_double) for name in ("stiffness", "damping", "caster_force", "caster_speed_reg",
                                      "caster_yaw_torque", "on_time_age", "max_setpoint_age", "arming_force",
                                      "liftoff_force", "grip_force")] + [
        ("encoder_resolution", c_double * JOINTS), ("drive", Drive * JOINTS)]


class StanceTransitionC(ctypes.Structure):
    _fields_ = [("time", c_double), ("lifted", c_uint8), ("planted", c_uint8), ("anchor", c_double * 3)]


class PlantC(ctypes.Structure):
    _fields_ = [("config", PlantConfig), ("m", ctypes.c_void_p), ("d", ctypes.c_void_p),
                ("motors_enabled", c_uint8), ("setpoint", fw.JointSetpointC * JOINTS),
                ("setpoint_time", c_double * JOINTS), ("push_force", c_double * 2), ("push_torque", c_double),
                ("push_until", c_double), ("stance", c_int32), ("switch_armed", c_uint8), ("grip_peak", c_double),
                ("grip_lost", c_uint8), ("grip_loss_side", c_uint8), ("grip_loss_time", c_double),
                ("grip_loss_force", c_double), ("transitions", StanceTransitionC * TRANSITIONS),
                ("n_transitions", c_uint32), ("transitions_dropped", c_uint32), ("has_gyro", c_uint8),
                ("gyro_errors", ctypes.POINTER(c_double)), ("gyro_count", c_uint32), ("gyro_next", c_uint32),
                ("gyro_time", c_double), ("gyro_value", c_double)]


class LoopC(ctypes.Structure):
    _fields_ = [("plant", ctypes.POINTER(PlantC)), ("servo", ctypes.c_void_p), ("period", c_int64),
                ("begun", c_uint8), ("begun_time", c_double), ("n_events", c_uint32),
                ("events", fw.LegEventC * fw.NUM_SIDES)]


MIRRORS = ((0, PlantConfig), (1, PlantC), (2, StanceTransitionC), (3, LoopC))
_P = ctypes.POINTER


def library_path() -> Path:
    override = os.environ.get("LLS_PLANT_LIB")
    if override:
        return Path(override)
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        return Path(get_package_prefix("lls_plant")) / "lib" / LIBRARY_NAME
    except PackageNotFoundError:
        raise FileNotFoundError("the lls_plant package is not in the ament index: run scripts/setup.sh, then "
                                "source scripts/env.sh") from None


@functools.lru_cache(maxsize=None)
def load() -> ctypes.CDLL:
    """The plant library, loaded once per process, its layouts checked."""
    path = library_path()
    if not path.is_file():
        raise FileNotFoundError(f"no plant library at {path}: run scripts/setup.sh (it builds lls_plant)")
    fw.load()                                   # the firmware library it links, with its layouts checked
    lib = ctypes.CDLL(str(path))
    plant, loop = _P(PlantC), _P(LoopC)
    signatures = {
        "lls_plant_abi_size": (c_uint32, [c_uint32]),
        "lls_plant_init": (None, [plant, _P(PlantConfig), ctypes.c_void_p, ctypes.c_void_p, c_uint8]),
        "lls_plant_reset": (None, [plant]),
        "lls_plant_start_stance": (None, [plant, c_int32, c_uint8]),
        "lls_plant_release_all": (None, [plant]),
        "lls_plant_set_gyro_errors": (None, [plant, _P(c_double), c_uint32]),
        "lls_plant_gyro_reading": (ctypes.c_int, [plant, _P(c_double)]),
        "lls_plant_servo_input": (ctypes.c_int, [plant, _P(fw.ServoInputC)]),
        "lls_plant_step": (None, [plant]),
        "lls_plant_pin_force": (None, [plant, c_int32, _P(c_double)]),
        "lls_hypot2": (c_double, [c_double, c_double]),
        "lls_loop_init": (None, [loop, plant, ctypes.c_void_p, c_int64]),
        "lls_loop_begin": (ctypes.c_int, [loop]),
        "lls_loop_finish": (None, [loop]),
        "lls_loop_run": (ctypes.c_int, [loop, c_int64, c_double, c_int64, c_int64]),
    }
    fw.declare(lib, signatures)
    fw.check_mirrors(path, MIRRORS, lib.lls_plant_abi_size, "lls_plant/plant_library.py")
    return lib
