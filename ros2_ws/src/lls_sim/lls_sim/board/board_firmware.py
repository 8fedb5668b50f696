"""What the motor board does, independent of the transport (docs/serial_protocol.md, section 4).

:class:`BoardFirmware` receives decoded packets (:meth:`BoardFirmware.receive`)
and, once per 1 ms period, samples its encoders and contact switches, runs
the impedance law of :mod:`lls_control.impedance` on the latest setpoints,
clips the currents and builds the STATE message (:meth:`BoardFirmware.control`).

Each IMPEDANCE frame names the board time of the sample it was computed from;
the law advances that setpoint's position along its velocity to the present
sample (``q_des + qd_des * age``, age at most the watchdog time), so the one
or two periods a command spends on the way (sample -> host -> board) do not
make the board track a reference that is late by as much.

Safety: the motors are driven only while armed; arming needs a CONFIG since
boot; while armed, no valid command for the watchdog time (default 20 ms)
turns the motors off and sets the WATCHDOG fault until the next ARM.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np

from lls_control.impedance import ImpedanceBatch, impedance_torque

from .protocol import (MOTOR_NAMES, NUM_MOTORS, Arm, ArmAction, BoardInfo, Config, Current, Fault, Hello,
                       Heartbeat, Impedance, Message, Packet, State, Status, age_us)


@dataclass(frozen=True)
class FirmwareParams:
    """Board constants: default watchdog [s], control period [s], identity."""

    watchdog: float = 0.02
    control_dt: float = 0.001
    firmware_version: int = 1
    board_id: int = 0


@dataclass(frozen=True)
class ControlOutput:
    """One period's result: joint torques to apply [N m], winding currents [A], the STATE to send."""

    torque: np.ndarray
    current: np.ndarray
    state: State


class BoardFirmware:
    """The board's state machine and 1 kHz loop."""

    def __init__(self, params: FirmwareParams = FirmwareParams()):
        self.params = params
        self.boot_count = 0
        self.setpoints = ImpedanceBatch(MOTOR_NAMES)
        self.boot(0.0)

    # ------------------------------------------------------------ lifecycle
    def boot(self, now: float) -> BoardInfo:
        """Power-up / reset: disarmed, unconfigured, RESET fault; returns the BOARD_INFO to announce."""
        self.boot_count += 1
        self.boot_time = now
        self.armed = False
        self.config: Optional[Config] = None
        self.watchdog = self.params.watchdog
        self.faults = Fault.RESET
        self.transient = Fault.NONE
        self.last_command_at = now
        self.last_command_seq = 0
        self.last_rx_seq = 0
        self.rx_bad_frames = 0
        self.setpoints.clear()
        self.setpoint_time = np.zeros(NUM_MOTORS)     # board time of each setpoint's sample [s]
        self.current_mode = np.zeros(NUM_MOTORS, bool)
        self.current_setpoint = np.zeros(NUM_MOTORS)
        self._last_counts: Optional[np.ndarray] = None
        return self.info()

    def info(self) -> BoardInfo:
        return BoardInfo(self.params.firmware_version, NUM_MOTORS, self.params.board_id,
                         int(round(self.watchdog * 1000)), self.boot_count)

    # ------------------------------------------------------------ host frames
    def rx_error(self) -> None:
        """A bad frame arrived (counted, flagged for one period)."""
        self.rx_bad_frames += 1
        self.transient |= Fault.RX_ERROR

    def receive(self, packet: Packet, now: float) -> List[Message]:
        """Handle one valid host frame; returns the messages to send back (if any)."""
        msg = packet.message
        if not isinstance(msg, (Hello, Heartbeat, Arm, Config, Impedance, Current)):
            self.rx_error()                        # a board -> host type sent to the board
            return []
        self.last_rx_seq = packet.seq
        if isinstance(msg, Hello):
            return [self.info()]
        if isinstance(msg, Arm):
            self._arm(now) if msg.action == ArmAction.ARM else self.disarm(Fault.HOST_DISARM)
        elif isinstance(msg, Config):
            self._configure(msg)
        elif isinstance(msg, Impedance):
            self._impedance(msg, packet.seq, now)
        elif isinstance(msg, Current):
            self._current(msg, packet.seq, now)
        return []

    def _arm(self, now: float) -> None:
        if self.armed:
            return                                 # a repeated ARM changes nothing
        if self.config is None:
            self.faults |= Fault.NOT_CONFIGURED
            return
        self.faults = Fault.NONE
        self.setpoints.clear()
        self.current_mode[:] = False
        self.armed = True
        self.last_command_at = now

    def disarm(self, reason: Fault = Fault.NONE) -> None:
        """Motors off at once, setpoints cleared."""
        self.armed = False
        self.faults |= reason
        self.setpoints.clear()
        self.current_mode[:] = False

    def _configure(self, msg: Config) -> None:
        if self.armed:
            return
        if not all(m.counts_per_rev > 0 and m.gear_ratio > 0 and m.torque_gain > 0 and m.current_limit >= 0
                   for m in msg.motors):
            self.rx_error()
            return
        self.config = msg
        if msg.watchdog_ms:
            self.watchdog = msg.watchdog_ms / 1000.0
        self._rad_per_count = np.array([m.rad_per_count for m in msg.motors])
        self._gain = np.array([m.torque_gain for m in msg.motors])
        self._limit = np.array([m.current_limit for m in msg.motors])

    def _impedance(self, msg: Impedance, seq: int, now: float) -> None:
        values = msg.position + msg.velocity + msg.effort + msg.kp + msg.kd
        if not all(math.isfinite(v) for v in values) or min(msg.kp + msg.kd) < 0.0:
            self.rx_error()
            return
        if not self.armed:
            return
        sample_time = now - 1e-6 * age_us(self._board_time_us(now), msg.sample_time_us)
        for i in range(NUM_MOTORS):
            if msg.mask & (1 << i):
                for name in ('position', 'velocity', 'effort', 'kp', 'kd'):
                    getattr(self.setpoints, name)[i] = getattr(msg, name)[i]
                self.setpoint_time[i] = sample_time
                self.current_mode[i] = False
        self._command_applied(seq, now)

    def _current(self, msg: Current, seq: int, now: float) -> None:
        if not all(math.isfinite(v) for v in msg.current):
            self.rx_error()
            return
        if not self.armed:
            return
        for i in range(NUM_MOTORS):
            if msg.mask & (1 << i):
                self.current_setpoint[i] = msg.current[i]
                self.current_mode[i] = True
        self._command_applied(seq, now)

    def _command_applied(self, seq: int, now: float) -> None:
        self.last_command_seq = seq
        self.last_command_at = now

    # ------------------------------------------------------------ 1 kHz loop
    def control(self, now: float, counts: Sequence[int], contacts: Sequence[bool]) -> ControlOutput:
        """One period: watchdog, encoder rates, impedance law, current limit, STATE."""
        counts = np.asarray(counts, dtype=np.int64)
        rate = self._rates(counts)
        if self.armed and now - self.last_command_at > self.watchdog + 1e-9:
            self.disarm(Fault.WATCHDOG)
        current = np.zeros(NUM_MOTORS)
        torque = np.zeros(NUM_MOTORS)
        if self.armed:
            current, torque = self._law(now, counts, rate)
        state = State(
            board_time_us=self._board_time_us(now),
            last_command_seq=self.last_command_seq, last_rx_seq=self.last_rx_seq,
            faults=int(self.faults | self.transient), status=int(self._status()),
            contacts=int(bool(contacts[0])) | (int(bool(contacts[1])) << 1),
            rx_bad_frames=self.rx_bad_frames & 0xFFFF,
            counts=tuple(int(c) for c in counts), rate=tuple(float(r) for r in rate),
            current=tuple(float(i) for i in current))
        self.transient = Fault.NONE
        return ControlOutput(torque, current, state)

    def _board_time_us(self, now: float) -> int:
        return int(round((now - self.boot_time) * 1e6))

    def _rates(self, counts: np.ndarray) -> np.ndarray:
        """Counts per second by differencing over the period (zero on the first sample)."""
        last = self._last_counts if self._last_counts is not None else counts
        self._last_counts = counts
        return (counts - last) / self.params.control_dt

    def _law(self, now: float, counts: np.ndarray, rate: np.ndarray):
        q = counts * self._rad_per_count
        qd = rate * self._rad_per_count
        # The setpoint advanced along its velocity to now (lls_control.impedance, the same law as the sim).
        age = np.clip(now - self.setpoint_time, 0.0, self.watchdog)
        tau = impedance_torque(self.setpoints, q, qd, age)
        current = np.where(self.current_mode, self.current_setpoint, tau / self._gain)
        clipped = np.clip(current, -self._limit, self._limit)
        if np.any(clipped != current):
            self.transient |= Fault.CURRENT_LIMIT
        return clipped, clipped * self._gain

    def _status(self) -> Status:
        status = Status.NONE
        if self.armed:
            status |= Status.ARMED
        if self.config is not None:
            status |= Status.CONFIGURED
        if self.current_mode.any():
            status |= Status.CURRENT_MODE
        return status
