"""A bench for the C leg servo: :class:`lls_board.leg_servo.GaitServo` fed one sample per 1 ms period.

A sample is what the board reads: the time, the four joint positions
(lls_control.leg_servo.JOINT_NAMES order), the two raw foot switches and, on
a board with a gyro, its yaw rate. Sample k is at time k * DT.
"""
import math

from lls_board.leg_servo import GaitServo
from lls_control.leg_plans import StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig

DT = 0.001
T = 0.16                                  # the configured step period [s]
OMEGA = 23.0
HIP_TD = {'left': 1.04, 'right': -1.04}
#: The crank angle at a touch-down of eq. (1)'s phase 0: the phase plus pi/2 (paper III-A, lls_control.conventions).
TD_CRANK = 0.0 + math.pi / 2
#: Left in stance at its touch-down crank angle, right swinging from its lift-off hip angle.
Q0 = (1.04, TD_CRANK, -2.1, TD_CRANK)
CONFIG = ServoConfig(step_period=T)


def step0_plans(omega=OMEGA, phase=0.0, hip_td=HIP_TD, stance=None, swing=None):
    """Both legs' step-0 plans (the plan's default gains unless given: ``stance``/``swing`` keyword dicts)."""
    return {side: (StancePlan(side, 0, omega, phase, **(stance or {})),
                   SwingPlan(side, 0, hip_td[side], **(swing or {})))
            for side in ('left', 'right')}


def switches(left, right):
    return {'left': bool(left), 'right': bool(right)}


class Rig:
    """A servo started at time 0 from a sample, and the clock of its samples."""

    def __init__(self, contacts=(True, False), q=Q0, config=CONFIG, plans=None):
        self.k = 0
        self.q = tuple(q)
        self.contacts = switches(*contacts)
        self.servo = GaitServo(config, 0.0, self.q, self.contacts, plans if plans is not None else step0_plans())

    @property
    def t(self):
        """The time of the next sample."""
        return self.k * DT

    def sample(self, contacts=None, q=None, rate=None):
        """Feed one sample (contacts, positions: held from the last sample unless given; rate: the gyro's,
        None without one); returns its events."""
        if contacts is not None:
            self.contacts = switches(*contacts)
        if q is not None:
            self.q = tuple(q)
        events = self.servo.sense(self.t, self.q, self.contacts, rate)
        self.k += 1
        return events

    def run(self, n, contacts=None, q=None, rates=None):
        """n samples with the same switches and positions; ``rates``: a number, a function of time, or None.
        Returns their events."""
        events = []
        for _ in range(n):
            rate = rates(self.t) if callable(rates) else rates
            events += self.sample(contacts, q, rate)
        return events
