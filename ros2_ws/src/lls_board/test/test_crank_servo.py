"""The crank through the C servo (paper III-A): eq. (1) in stance, the forward reset in swing.

Eq. (1): l(t) = l0 - l_dev sin(omega t + phi) from the touch-down. A crank at
angle alpha puts the slider at l0 + l_dev cos(alpha) (infinite rod), so eq. (1)
is the crank turning at constant omega from its touch-down angle phi + pi/2.
"""
import math
import sys
from pathlib import Path

import pytest

from lls_control.contact_events import EventKind
from lls_control.crank_servo import CrankGains
from lls_control.leg_servo import ServoConfig

sys.path.insert(0, str(Path(__file__).resolve().parent))   # servo_rig.py, next to this file
from servo_rig import OMEGA, T, Rig, step0_plans  # noqa: E402

L0, L_DEV = 0.14, 0.015
PHASE = 0.4
TD = PHASE + math.pi / 2          # the crank angle at touch-down
TWO_PI = 2.0 * math.pi


def eq1(t, omega=OMEGA, phase=PHASE):
    return L0 - L_DEV * math.sin(omega * t + phase)


def slider(alpha):
    return L0 + L_DEV * math.cos(alpha)


def congruent(a, b):
    return math.isclose(math.remainder(a - b, TWO_PI), 0.0, abs_tol=1e-9)


def left_crank(rig, t):
    return rig.servo.command(t)[1]


def linspace(a, b, n):
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def hermite(q0, q1, rate, duration, u):
    """The cubic Hermite from (q0, rate) to (q1, rate) in ``duration``, u in [0, duration]: (angle, rate)."""
    s = u / duration
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    m = rate * duration
    return (h00 * q0 + h10 * m + h01 * q1 + h11 * m,
            (d00 * q0 + d10 * m + d01 * q1 + d11 * m) / duration)


@pytest.mark.parametrize('profile', ['hermite', 'ramp_hold'])
def test_stance_is_eq1_and_swing_resets_forwards_to_the_touchdown_angle(profile):
    config = ServoConfig(L0, L_DEV, T, crank=CrankGains(reset_profile=profile))
    q = (1.04, TD - 0.01, -2.1, TD)
    rig = Rig((True, False), q, config, step0_plans(phase=PHASE))
    # Stance 0 from t = 0: the crank is within the start tolerance of its touch-down angle.
    for _ in range(160):
        t = rig.t
        rig.sample()
        crank = left_crank(rig, t)
        assert slider(crank.position) == pytest.approx(eq1(t), abs=1e-12)
        assert crank.position == pytest.approx(TD + OMEGA * t, abs=1e-12)
        assert crank.velocity == OMEGA
        assert (crank.kp, crank.kd, crank.effort) == (6.0, 0.12, 0.0)      # the stance plan's PD
    # Lift-off (both feet off: the right leg is in the air all along).
    (lo,) = rig.run(2, contacts=(False, False))
    assert lo.kind == EventKind.LIFTOFF and lo.side == 'left' and lo.time == pytest.approx(T)
    alpha_lo = TD + OMEGA * lo.time                                          # the stance reference there
    measured = lo.time - 0.0
    reset_time = 0.95 * (0.5 * measured + 0.5 * T)                           # reset_fraction of the predicted swing
    # The target: the first angle congruent to the touch-down angle at least omega T_reset / 3 ahead.
    turns = math.ceil((alpha_lo + OMEGA * reset_time / 3.0 - TD) / TWO_PI)
    target = TD + turns * TWO_PI
    us = linspace(0.0, reset_time, 200)
    swing = [left_crank(rig, lo.time + u) for u in us]
    assert all(b.position - a.position >= -1e-12 for a, b in zip(swing, swing[1:]))   # never turns backwards
    assert swing[-1].position == pytest.approx(target, abs=1e-9)
    assert congruent(swing[-1].position, TD) and swing[-1].position >= alpha_lo
    for u, crank in zip(us[:-1], swing[:-1]):
        if profile == 'ramp_hold':
            speed = (target - alpha_lo) / reset_time
            expected = (alpha_lo + speed * u, speed)
        else:
            expected = hermite(alpha_lo, target, OMEGA, reset_time, u)
        assert (crank.position, crank.velocity) == pytest.approx(expected, abs=1e-9)
    after = left_crank(rig, lo.time + reset_time + 0.005)
    if profile == 'ramp_hold':                   # held at the target until the touch-down
        assert (after.position, after.velocity) == pytest.approx((target, 0.0), abs=1e-12)
    else:                                        # on at omega past the target
        assert (after.position, after.velocity) == pytest.approx((target + OMEGA * 0.005, OMEGA), abs=1e-9)
    # Touch-down at T + 0.16: stance 2 starts at the reset angle, on eq. (1) again.
    rig.run(160 - 2, contacts=(False, False))
    (td,) = rig.run(2, contacts=(True, False))
    assert td.kind == EventKind.TOUCHDOWN and td.time == pytest.approx(2 * T)
    for tau in linspace(0.0, 0.1, 11):
        crank = left_crank(rig, td.time + tau)
        assert crank.position == pytest.approx(target + OMEGA * tau, abs=1e-9)
        assert slider(crank.position) == pytest.approx(eq1(tau), abs=1e-12)
        assert crank.velocity == OMEGA


@pytest.mark.parametrize('offset, turns', [(-0.01, 0), (0.04, 0), (0.06, 1), (0.1, 1), (-1.0, 0),
                                           (TWO_PI - 0.03, 1), (-TWO_PI + 0.03, -1)])
def test_a_leg_started_in_stance_takes_the_first_touchdown_angle_at_most_0_05_rad_behind_its_crank(offset, turns):
    rig = Rig((True, False), (1.04, TD + offset, -2.1, TD), ServoConfig(L0, L_DEV, T), step0_plans(phase=PHASE))
    rig.sample()
    assert left_crank(rig, 0.0).position == pytest.approx(TD + turns * TWO_PI, abs=1e-12)
    assert left_crank(rig, 0.01).position == pytest.approx(TD + turns * TWO_PI + OMEGA * 0.01, abs=1e-12)


def test_the_other_legs_events_leave_a_crank_in_stance():
    rig = Rig((True, True), (1.04, TD, -1.04, TD), ServoConfig(L0, L_DEV, T), step0_plans(phase=PHASE))
    rig.run(100)
    events = rig.run(100, contacts=(True, False))              # the right foot lifts off at 0.1 s
    assert [(e.kind, e.side) for e in events] == [(EventKind.LIFTOFF, 'right')]
    assert rig.servo.in_stance('left') and not rig.servo.in_stance('right')
    for t in (0.1, 0.15, 0.199):
        crank = left_crank(rig, t)
        assert (crank.position, crank.velocity) == pytest.approx((TD + OMEGA * t, OMEGA), abs=1e-12)


def test_a_swing_crank_started_off_the_ground_resets_from_its_own_angle():
    """A leg that starts in the air resets from its measured crank angle (no stance to end)."""
    rig = Rig((True, False), (1.04, TD, -2.1, 1.0), ServoConfig(L0, L_DEV, T), step0_plans(phase=PHASE))
    rig.sample()
    reset_time = 0.95 * T
    turns = math.ceil((1.0 + OMEGA * reset_time / 3.0 - TD) / TWO_PI)
    target = TD + turns * TWO_PI
    speed = (target - 1.0) / reset_time                        # the default reset: ramp, then hold
    right = rig.servo.command(0.05)[3]
    assert (right.position, right.velocity) == pytest.approx((1.0 + speed * 0.05, speed), abs=1e-12)
    assert rig.servo.command(0.5)[3].position == pytest.approx(target, abs=1e-12)
    assert congruent(target, TD) and target > 1.0
