"""The motor board's state machine, the C firmware's (``firmware/src/board.c``), for Python callers.

:class:`BoardFirmware` owns one ``lls_board`` (a ctypes buffer) and calls the
firmware on it: the bytes the host sent go in (:meth:`BoardFirmware.receive_bytes`:
frame decoder, HELLO / HEARTBEAT / ARM / CONFIG / plans / bench streams), one
control period runs per :meth:`BoardFirmware.control` (encoder counts and foot
switches in, winding currents and joint torques out), and the frames the board
sends (BOARD_INFO, PLAN_ACK, CONTACT_EVENT, STATE, numbered) come out as wire
bytes (:meth:`BoardFirmware.tx_take`). Every number is the firmware's.

The structures below mirror ``firmware/include/lls_fw/board.h`` (and
``protocol.h``'s CONFIG) field for field; each one's size is checked against the
library's (``lls_abi_size``) when this module first loads it, as
:mod:`lls_board.firmware_library` does for the servo's.
Time [s]; channel order left_hip, left_crank, right_hip, right_crank; feet left, right.
"""
from __future__ import annotations

import ctypes
import functools
import math
from typing import Dict, Optional, Sequence, Tuple

from . import firmware_library as fw

c_double, c_float, c_uint8, c_uint16, c_uint32, c_int32, c_int64, c_uint64, c_size_t = (
    ctypes.c_double, ctypes.c_float, ctypes.c_uint8, ctypes.c_uint16, ctypes.c_uint32, ctypes.c_int32,
    ctypes.c_int64, ctypes.c_uint64, ctypes.c_size_t)

NUM_MOTORS = 4
BAD_CAUSES = ("cobs", "short", "crc", "version", "type", "length", "oversize")   # lls_bad_cause order
#: lls_plan_result codes of the refusals -> the host's reason names (lls_control.leg_plans.PlanReject values).
REJECT_NAMES = {2: "not_finite", 3: "bad_side", 4: "omega_range", 5: "phase_range", 6: "angle_range",
                7: "gain_range", 8: "fraction_range", 9: "step_past", 10: "yaw_range"}
PARAMS_PROBLEMS = {1: "watchdog must be finite, > 0 s and at most 65.535 s", 2: "control_dt must be finite and > 0 s",
                   3: "stream_timeout must be finite and > 0 s", 4: "state_decimation must be >= 1"}
SIDE_CODES = {"left": 0, "right": 1}


class BoardParamsC(ctypes.Structure):
    _fields_ = [("watchdog", c_double), ("control_dt", c_double), ("stream_timeout", c_double),
                ("state_decimation", c_uint32), ("event_repeats", c_uint32), ("firmware_version", c_uint16),
                ("board_id", c_uint8)]


class BoardCountersC(ctypes.Structure):
    _fields_ = [("rx_bytes", c_uint32), ("rx_frames", c_uint32), ("rx_bad_frames", c_uint32),
                ("rx_bad_cause", c_uint32 * len(BAD_CAUSES)), ("plans_loaded", c_uint32),
                ("plans_repeated", c_uint32), ("plans_rejected", c_uint32),
                ("plans_rejected_by", c_uint32 * fw.PLAN_RESULT_COUNT), ("stance_plans_late", c_uint32),
                ("swing_plans_late", c_uint32), ("tx_frames", c_uint32), ("tx_bytes", c_uint32),
                ("tx_dropped_frames", c_uint32), ("event_repeats_dropped", c_uint32)]


class BoardStatusC(ctypes.Structure):
    _fields_ = [("armed", c_uint8), ("configured", c_uint8), ("servo_running", c_uint8), ("status", c_uint8),
                ("faults", c_uint16), ("transient", c_uint16), ("streaming", c_uint8), ("current_mode", c_uint8),
                ("last_command_seq", c_uint16), ("last_rx_seq", c_uint16), ("tx_seq", c_uint16),
                ("boot_count", c_uint32), ("state_decimation", c_uint32), ("tx_pending", c_uint32),
                ("event_repeats_pending", c_uint32), ("watchdog", c_double), ("boot_time", c_double),
                ("last_heartbeat_at", c_double), ("periods", c_uint64), ("step_index", c_int64)]


class MotorConfigC(ctypes.Structure):
    _fields_ = [("counts_per_rev", c_uint32), ("gear_ratio", c_float), ("current_limit", c_float),
                ("torque_gain", c_float)]


class ConfigMsgC(ctypes.Structure):
    _fields_ = [("watchdog_ms", c_uint16), ("state_decimation", c_uint16), ("motors", MotorConfigC * NUM_MOTORS),
                ("servo", fw.ServoConfigC)]


#: (lls_abi_struct index, mirror); lls_board itself is opaque here (its size is asked for).
MIRRORS = ((8, BoardParamsC), (9, BoardCountersC), (10, BoardStatusC), (12, ConfigMsgC))
ABI_BOARD = 11

_P = ctypes.POINTER


@functools.lru_cache(maxsize=None)
def load() -> ctypes.CDLL:
    """The firmware library (:func:`lls_board.firmware_library.load`) with the board's functions declared
    and its structures' layouts checked."""
    lib = fw.load()
    board = ctypes.c_void_p
    signatures = {
        "lls_board_default_params": (None, [_P(BoardParamsC)]),
        "lls_board_params_check": (ctypes.c_int, [_P(BoardParamsC)]),
        "lls_board_boot": (ctypes.c_int, [board, _P(BoardParamsC), c_double]),
        "lls_board_receive_bytes": (c_uint32, [board, ctypes.c_char_p, c_size_t, c_double]),
        "lls_board_rx_error": (None, [board]),
        "lls_board_control": (None, [board, c_double, _P(c_int32), _P(c_uint8), c_uint8, c_double, _P(c_double),
                                     _P(c_double)]),
        "lls_board_tx_take": (c_size_t, [board, ctypes.c_void_p, c_size_t]),
        "lls_board_tx_pending": (c_size_t, [board]),
        "lls_board_get_counters": (None, [board, _P(BoardCountersC)]),
        "lls_board_get_status": (None, [board, _P(BoardStatusC)]),
        "lls_board_held_stance_plan": (ctypes.c_int, [board, ctypes.c_uint, _P(fw.StancePlanC)]),
        "lls_board_held_swing_plan": (ctypes.c_int, [board, ctypes.c_uint, _P(fw.SwingPlanC)]),
        "lls_board_servo": (ctypes.c_void_p, [board]),
        "lls_board_config": (_P(ConfigMsgC), [board]),
    }
    fw.declare(lib, signatures)
    fw.check_mirrors(fw.library_path(), MIRRORS, lib.lls_abi_size, "lls_board/board.py")
    return lib


def default_params() -> BoardParamsC:
    """The firmware's defaults (lls_board_default_params)."""
    params = BoardParamsC()
    load().lls_board_default_params(ctypes.byref(params))
    return params


class BoardFirmware:
    """One motor board (the firmware's lls_board), booted at ``boot_time`` (its BOARD_INFO queued).

    Keyword arguments override the firmware's default parameters (``watchdog`` [s], ``control_dt`` [s],
    ``state_decimation``, ``stream_timeout`` [s], ``event_repeats``, ``firmware_version``, ``board_id``).
    """

    def __init__(self, boot_time: float = 0.0, **params):
        self._lib = lib = load()
        self.params = default_params()
        for name, value in params.items():
            if name not in dict(BoardParamsC._fields_):
                raise TypeError(f"BoardFirmware: unknown parameter {name!r}")
            setattr(self.params, name, value)
        self._state = ctypes.create_string_buffer(int(lib.lls_abi_size(ABI_BOARD)))   # zeroed: boot 1 next
        self._counts = (c_int32 * NUM_MOTORS)()
        self._contacts = (c_uint8 * 2)()
        self._current = (c_double * NUM_MOTORS)()
        self._torque = (c_double * NUM_MOTORS)()
        self._tx = ctypes.create_string_buffer(8192)
        self.boot(boot_time)

    @property
    def address(self) -> int:
        """The address of the firmware's lls_board (for C code that runs this board's periods)."""
        return ctypes.addressof(self._state)

    # ------------------------------------------------------------ lifecycle, link
    def boot(self, now: float) -> None:
        """Power-up / reset at ``now``: disarmed, unconfigured, no plans, RESET; a BOARD_INFO queued."""
        code = self._lib.lls_board_boot(self._state, ctypes.byref(self.params), now)
        if code != 0:
            raise ValueError(f"board parameters refused: {PARAMS_PROBLEMS.get(code, code)}")

    def receive_bytes(self, data: bytes, now: float) -> int:
        """What the host sent, received at ``now``; returns the valid frames in it."""
        data = bytes(data)
        return int(self._lib.lls_board_receive_bytes(self._state, data, len(data), now))

    def rx_error(self) -> None:
        """A bad frame the transport saw (counted, RX_ERROR)."""
        self._lib.lls_board_rx_error(self._state)

    def control(self, now: float, counts: Sequence[int], contacts: Sequence[bool],
                yaw_rate: Optional[float] = None) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
        """One control period: (winding currents [A], joint torques [N m]); ``yaw_rate`` [rad/s] on a board
        with a gyro (None: none)."""
        c = self._counts
        c[0], c[1], c[2], c[3] = counts[0], counts[1], counts[2], counts[3]
        self._contacts[0] = bool(contacts[0])
        self._contacts[1] = bool(contacts[1])
        has_gyro = yaw_rate is not None
        self._lib.lls_board_control(self._state, now, c, self._contacts, has_gyro,
                                    float(yaw_rate) if has_gyro else math.nan, self._current, self._torque)
        return tuple(self._current), tuple(self._torque)

    def tx_take(self) -> bytes:
        """Every queued byte the board sends (its frames, in order), removed from its TX ring."""
        out = []
        while True:
            n = self._lib.lls_board_tx_take(self._state, self._tx, len(self._tx))
            if not n:
                return b"".join(out)
            out.append(self._tx.raw[:n])

    @property
    def tx_pending(self) -> int:
        return int(self._lib.lls_board_tx_pending(self._state))

    # ------------------------------------------------------------ views
    def status(self) -> BoardStatusC:
        out = BoardStatusC()
        self._lib.lls_board_get_status(self._state, ctypes.byref(out))
        return out

    def counters(self) -> BoardCountersC:
        out = BoardCountersC()
        self._lib.lls_board_get_counters(self._state, ctypes.byref(out))
        return out

    @property
    def armed(self) -> bool:
        return bool(self.status().armed)

    @property
    def faults(self) -> int:
        """The latched fault flags (LLS_FAULT_*)."""
        return int(self.status().faults)

    @property
    def watchdog(self) -> float:
        """The host watchdog in force [s]."""
        return float(self.status().watchdog)

    @property
    def decimation(self) -> int:
        return int(self.status().state_decimation)

    @property
    def servo_running(self) -> bool:
        return bool(self.status().servo_running)

    @property
    def step_index(self) -> int:
        return int(self.status().step_index)

    def config(self) -> Optional[ConfigMsgC]:
        """A copy of the CONFIG in force, None before the first valid one."""
        pointer = self._lib.lls_board_config(self._state)
        if not pointer:
            return None
        return ConfigMsgC.from_buffer_copy(pointer.contents)

    def held_plan(self, kind: str, side: str):
        """The plan a leg holds (``kind`` 'stance' or 'swing') as the firmware's struct
        (lls_board.firmware_library.StancePlanC / SwingPlanC), None if none yet."""
        if kind == "stance":
            out, function = fw.StancePlanC(), self._lib.lls_board_held_stance_plan
        else:
            out, function = fw.SwingPlanC(), self._lib.lls_board_held_swing_plan
        if side not in SIDE_CODES or not function(self._state, SIDE_CODES[side], ctypes.byref(out)):
            return None
        return out

    def health(self) -> Dict[str, int]:
        """Counters since boot: plans loaded / repeated / refused (by reason), bad frames,
        late plans once the servo runs; and the link's: bytes and frames in and out, bad frames by cause,
        TX frames dropped, event repeats dropped."""
        c = self.counters()
        out = {"plans_loaded": c.plans_loaded, "plans_repeated": c.plans_repeated,
               "plans_rejected": c.plans_rejected, "rx_bad_frames": c.rx_bad_frames}
        out.update({f"rejected_{name}": c.plans_rejected_by[code] for code, name in REJECT_NAMES.items()
                    if c.plans_rejected_by[code]})
        if self.servo_running:
            out.update(stance_plans_late=c.stance_plans_late, swing_plans_late=c.swing_plans_late)
        out.update(rx_bytes=c.rx_bytes, rx_frames=c.rx_frames, tx_frames=c.tx_frames, tx_bytes=c.tx_bytes,
                   tx_dropped_frames=c.tx_dropped_frames, event_repeats_dropped=c.event_repeats_dropped)
        out.update({f"bad_{cause}": c.rx_bad_cause[k] for k, cause in enumerate(BAD_CAUSES)})
        return out
