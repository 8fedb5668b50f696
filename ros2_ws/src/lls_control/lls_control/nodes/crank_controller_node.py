"""``crank_controller`` node: stance-phase crank control (eq. 1), reset in swing.

``ros2 run lls_control crank_controller``

For each leg a :class:`lls_control.crank_controller.CrankController`: in
stance the crank turns at constant omega from its touch-down angle (eq. 1),
in swing it is reset to the touch-down angle. omega and the touch-down phase
of each stance come with the planner's stance plan (the gait table at the
commanded speed), unless the ``omega`` parameter fixes omega. Publishes
``/crank_controller/joint_commands`` (left_crank, right_crank), one per tick.
"""
from __future__ import annotations

from lls_control.crank_controller import CrankController, CrankGains
from lls_control.crank_trajectory import CrankProfile
from lls_control.nodes.conversions import SIDE_OF_LEG
from lls_control.nodes.leg_controller_node import COMMON_PARAMETERS, SIDES, LegControllerNode  # noqa: F401 (YAML)
from lls_control.nodes.node_main import run_node
from lls_control.nodes.parameters import ParamSpec

# Defaults are the core's (CrankGains), so the node and the standalone runner agree.
PARAMETERS = (
    ParamSpec('kp', CrankGains.kp, 'crank PD stiffness [N m/rad]', 0.001, 1000.0),
    ParamSpec('kd', CrankGains.kd, 'crank PD damping [N m s/rad]', 0.0, 100.0),
    ParamSpec('omega', 0.0, 'crank speed in stance [rad/s]; 0: from the gait table', 0.0, 500.0),
    ParamSpec('reset_fraction', CrankGains.reset_fraction, 'part of the swing used to reset the crank',
              0.01, 1.0),
    ParamSpec('min_reset_time', CrankGains.min_reset_time, 'shortest crank reset [s]', 0.001, 1.0),
    ParamSpec('reset_profile', CrankGains.reset_profile, 'crank motion in swing',
              choices=('hermite', 'ramp_hold')),
    ParamSpec('adapt_stance_time', CrankGains.adapt_stance_time,
              'predict the swing from the measured stances (else the gait table\'s period)'),
    ParamSpec('stance_time_weight', CrankGains.stance_time_weight,
              'weight of the newest stance in that prediction', 0.001, 1.0),
    ParamSpec('l0', 0.14, 'leg rest length l0 of eq. (1) [m]', 0.01, 1.0),
    ParamSpec('l_dev', 0.015, 'crank length l_dev of eq. (1) [m]', 0.0, 0.5),
)


class CrankControllerNode(LegControllerNode):
    def __init__(self):
        super().__init__('crank_controller', PARAMETERS)
        self.gains = CrankGains(**{k: self.p[k] for k in (
            'kp', 'kd', 'reset_fraction', 'min_reset_time', 'reset_profile', 'adapt_stance_time',
            'stance_time_weight')})

    def profile(self, plan) -> CrankProfile:
        omega = self.p['omega'] if self.p['omega'] > 0.0 else plan.omega
        return CrankProfile(self.p['l0'], self.p['l_dev'], omega, plan.crank_phase_td)

    def make_legs(self, t, joints, contacts, plans):
        return {side: CrankController(side, self.profile(plans[side]), plans[side].stance_duration,
                                      self.gains, in_stance=contacts[side], start_time=t,
                                      crank_angle_now=joints[f'{side}_crank'][0])
                for side in SIDES}

    def leg_event(self, event, joints) -> None:
        self.legs[event.side].on_event(event, joints[f'{event.side}_crank'][0])

    def apply_plan(self, plan, t) -> None:
        self.legs[SIDE_OF_LEG[plan.leg]].set_profile(self.profile(plan))


def main(args=None) -> int:
    return run_node(CrankControllerNode, 'crank_controller', args)


if __name__ == '__main__':
    raise SystemExit(main())
