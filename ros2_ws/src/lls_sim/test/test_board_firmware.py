"""The board firmware without a transport: arming, watchdog, configuration, the 1 kHz law."""
import math

import numpy as np
import pytest

from lls_sim.board import protocol as p
from lls_sim.board.board_firmware import BoardFirmware, FirmwareParams

DT = 0.001
CPR = 2048
RATIOS = (20.0, 50.0, 20.0, 50.0)
GAINS = (0.5, 1.2, 0.5, 1.2)          # N m / A
LIMIT = 12.0


def config(watchdog_ms=20):
    return p.Config(watchdog_ms, tuple(p.MotorConfig(CPR, r, LIMIT, g) for r, g in zip(RATIOS, GAINS)))


def impedance(q, qd=(0.0,) * 4, tau=(0.0,) * 4, kp=(0.0,) * 4, kd=(0.0,) * 4, mask=p.ALL_MOTORS, sample_us=0):
    return p.Impedance(mask, sample_us, tuple(q), tuple(qd), tuple(tau), tuple(kp), tuple(kd))


class Board:
    """A firmware plus a counter of host sequence numbers and a board clock."""

    def __init__(self, watchdog=0.02):
        self.fw = BoardFirmware(FirmwareParams(watchdog=watchdog))
        self.seq = 0
        self.t = 0.0

    def send(self, msg):
        self.seq += 1
        return self.fw.receive(p.Packet(self.seq, msg), self.t)

    def step(self, counts=(0, 0, 0, 0), contacts=(False, False)):
        out = self.fw.control(self.t, counts, contacts)
        self.t = round(self.t + DT, 9)
        return out


def armed_board(**kw):
    b = Board(**kw)
    b.send(config())
    b.send(p.Arm(p.ArmAction.ARM))
    return b


def test_boot_state_and_hello():
    b = Board()
    out = b.step()
    assert out.state.faults & p.Fault.RESET
    assert not out.state.armed
    assert b.send(p.Hello(1)) == [p.BoardInfo(1, 4, 0, 20, 1)]
    b.fw.boot(1.0)
    assert b.send(p.Hello(2))[0].boot_count == 2


def test_arm_needs_a_config_first():
    b = Board()
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step().state
    assert not state.armed and state.faults & p.Fault.NOT_CONFIGURED
    b.send(config())
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step().state
    assert state.armed and state.faults == 0 and state.status & p.Status.CONFIGURED


def test_watchdog_disarms_after_20_ms_without_a_command_until_rearmed():
    b = armed_board()
    for _ in range(50):                       # commands every ms: stays armed
        b.send(impedance((0.1,) * 4, kp=(1.0,) * 4))
        assert b.step().state.armed
    silent_steps = 0
    while b.step().state.armed:
        silent_steps += 1
        b.send(p.Heartbeat(0))                # a heartbeat does not feed the watchdog
        assert silent_steps < 100
    # Last command at t0; still armed at t0 + 20 ms; off at the first period after.
    assert silent_steps == 20
    out = b.step()
    assert out.state.faults & p.Fault.WATCHDOG and not out.state.armed
    assert np.all(out.torque == 0.0) and np.all(out.current == 0.0)
    b.send(impedance((0.1,) * 4, kp=(1.0,) * 4))      # commands do not re-arm
    assert not b.step().state.armed
    b.send(p.Arm(p.ArmAction.ARM))
    state = b.step().state
    assert state.armed and not state.faults & p.Fault.WATCHDOG


def test_configured_watchdog_time():
    b = Board()
    b.send(config(watchdog_ms=5))
    b.send(p.Arm(p.ArmAction.ARM))
    assert [b.step().state.armed for _ in range(8)] == [True] * 6 + [False] * 2


def test_law_is_the_impedance_law_on_encoder_counts_with_current_limit():
    b = armed_board()
    kp, kd, q_des, qd_des, tau_ff = (2.0, 3.0, 0.4, 0.5), (0.05, 0.1, 0.0, 0.02), (0.1, -0.2, 0.3, 0.0), \
        (1.0, 0.0, -1.0, 2.0), (0.01, -0.02, 0.0, 100.0)
    b.send(impedance(q_des, qd_des, tau_ff, kp, kd))   # computed for the sample at t = 0
    b.step(counts=(1000, -500, 0, 20))
    out = b.step(counts=(1010, -520, 3, 20))       # rates: (+10, -20, +3, 0) counts per ms; t = 1 ms
    for i in range(4):
        rad = 2 * math.pi / (CPR * RATIOS[i])
        q = (1000, -500, 0, 20)[i] * rad + ((10, -20, 3, 0)[i]) * rad
        qd = (10, -20, 3, 0)[i] * rad / DT
        # q_des advanced along qd_des from the command's sample (t = 0) to this period's (1 ms).
        tau = kp[i] * (q_des[i] + qd_des[i] * DT - q) + kd[i] * (qd_des[i] - qd) + tau_ff[i]
        current = max(-LIMIT, min(LIMIT, tau / GAINS[i]))
        assert out.current[i] == pytest.approx(current, rel=1e-5, abs=1e-6)
        assert out.torque[i] == pytest.approx(current * GAINS[i], rel=1e-5, abs=1e-6)
        assert out.state.rate[i] == pytest.approx((10, -20, 3, 0)[i] / DT)
    assert out.current[3] == LIMIT and out.state.faults & p.Fault.CURRENT_LIMIT


def torque_after(delay_periods, sample_us, watchdog=0.02, kp=2.0, qd_des=3.0):
    """Torque on channel 0 (q = 0) in the period ``delay_periods`` after t = 5 ms, for q_des = 0."""
    b = Board(watchdog=watchdog)
    b.send(config(watchdog_ms=int(watchdog * 1000)))
    b.send(p.Arm(p.ArmAction.ARM))
    for _ in range(5):
        b.step()
    for _ in range(delay_periods):
        b.send(impedance((0.0,) * 4, kp=(kp,) * 4))        # keeps the watchdog fed
        b.step()
    b.send(impedance((0.0,) * 4, qd=(qd_des,) * 4, kp=(kp,) * 4, sample_us=sample_us))
    return b.step().torque[0]


def test_a_setpoint_late_by_some_periods_is_executed_as_meant_for_its_sample():
    """q_des + qd_des (now - sample time): the same torque however long the frame took to arrive."""
    kp, qd = 2.0, 3.0
    fresh = torque_after(0, 5000)
    assert fresh == pytest.approx(0.0, abs=1e-12)                 # meant for this very sample
    for late in (1, 2, 5):
        # Sampled at 5 ms, executed at (5 + late) ms: the reference has moved on by qd * late ms.
        assert torque_after(late, 5000) == pytest.approx(kp * qd * late * DT, rel=1e-9)
    # Never further than the watchdog time, never backwards (a sample time ahead of the board).
    assert torque_after(0, 5000 - 200_000) == pytest.approx(kp * qd * 0.02, rel=1e-9)
    assert torque_after(0, 5000 + 3000) == pytest.approx(0.0, abs=1e-12)


def test_mask_keeps_the_other_channels_and_last_command_seq_is_reported():
    b = armed_board()
    b.send(impedance((0.0,) * 4, tau=(0.1, 0.2, 0.3, 0.4)))
    b.send(impedance((0.0,) * 4, tau=(9.0, 9.0, 0.5, 9.0), mask=0b0100))
    out = b.step()
    assert out.torque == pytest.approx([0.1, 0.2, 0.5, 0.4])
    assert out.state.last_command_seq == b.seq


def test_commands_while_disarmed_and_bad_values_are_not_applied():
    b = Board()
    b.send(config())
    b.send(impedance((0.0,) * 4, tau=(0.1,) * 4))
    out = b.step()
    assert np.all(out.torque == 0.0) and out.state.last_command_seq == 0
    b.send(p.Arm(p.ArmAction.ARM))
    b.send(impedance((float('nan'),) * 4))
    b.send(impedance((0.0,) * 4, kp=(-1.0,) * 4))
    out = b.step()
    assert out.state.rx_bad_frames == 2 and out.state.faults & p.Fault.RX_ERROR
    assert np.all(out.torque == 0.0)


def test_disarm_and_current_mode_and_contacts():
    b = armed_board()
    b.send(p.Current(p.ALL_MOTORS, (1.0, -2.0, 20.0, 0.0)))
    out = b.step(contacts=(True, False))
    assert out.current == pytest.approx([1.0, -2.0, LIMIT, 0.0])
    assert out.state.status & p.Status.CURRENT_MODE and out.state.contacts == 0b01
    b.send(p.Arm(p.ArmAction.DISARM))
    out = b.step(contacts=(False, True))
    assert not out.state.armed and np.all(out.torque == 0.0) and out.state.contacts == 0b10
    assert out.state.faults & p.Fault.HOST_DISARM


def test_config_is_ignored_while_armed():
    b = armed_board()
    b.send(p.Config(5, config().motors))
    assert b.fw.watchdog == 0.02
