"""Speed steps in a few strides: the leg angles follow the robot's speed, the crank leads it.

A new speed command far from the robot's speed starts a transition. Each stance of it runs a gait
made of two gaits of the table (eqs. 1-4):

- the leg angles (beta_des^TD, beta_des^LO of eqs. 2-4, the touch-down state, the stance period) of
  the gait for the speed the robot has, its leg odometry's last stride; when slowing to a command
  below ``legs_ahead_below``, of the gait for a speed above it: ``legs_ahead_gain`` times the speed
  error, at most ``legs_ahead_max``;
- the crank speed omega of eq. (1) of the gait for that speed plus a lead towards the command:
  the speed error, at most ``lead_up``, when speeding up; ``down_gain`` times the error, at most
  ``lead_down`` (by robot speed), when slowing down.

The crank sets the energy per stance, so the robot accelerates or brakes, while its feet land
where the gait of its present speed puts them. When the stride speed is within ``leave`` of the
command, the transition hands over to the command's own gait and ends (the speed loop and the ramp
of lls_control.speed_ramp are in charge again until the next command).

Why this design (measured on the MuJoCo robot, docs/speed_range.md): moving the whole gait
(omega and beta_des together) faster than about 0.01 m/s per stance lets the robot fall behind its
gait, and a gait for a speed the robot does not have costs it its lateral bounce (the heading at
touch-down 0.22 -> 0.03 rad) and then stalls it. With the leg angles held at the robot's speed and
the crank up to 0.2 m/s ahead, +-0.3 m/s steps from 1.0 m/s up settle in 7-10 strides, steps up
from 0.6-0.7 m/s in 6-9. The window is narrow where the robot is slowest: from 0.6 m/s a lead of
0.15 or 0.25 m/s stalls it. Slowing, the robot goes on decelerating for a stride or two after
the crank is back at the command's speed; ``down_gain`` < 1 takes that undershoot out (1.3 -> 1.0
m/s settled in 7-12 strides with the error itself as the lead, 8-9 with 0.75 of it). After a planned
brake (lls_control.brake_plan) 0.6 of it undershoots less (docs/speed_range.md).

Slowing into the slow gaits (below 0.9 m/s) the braking crank costs the robot its lateral bounce
(the heading at touch-down 0.22 -> 0.1 rad at 0.7 m/s), which the slow gaits need larger than the
fast ones (0.30 rad at 0.7 m/s, 0.22 at 1.0); regrowing after the hand-over it rang the speed for
20 strides or stalled the robot. A smaller beta_des^TD gives a larger bounce (measured: -0.01 rad of
touch-down angle, +0.06 rad of heading at the next touch-down, at 0.7 m/s), and the faster gaits
have the smaller one, so the legs run a gait 0.3 x the error (at most 0.1 m/s) ahead of the robot:
1.0 -> 0.7 m/s settles in 10-13 strides instead of 16-20. With the legs at the robot's speed the
same step fell; 0.5 x the error, or twice the crank's lead, fell too. After a planned brake the step
to 0.9 m/s wants them too (1.2 -> 0.9 in 7 strides, against 6-11 with the legs at the robot's
speed), hence ``legs_ahead_below`` 0.95.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from lls_control.knobs import knob


@dataclass(frozen=True)
class TransitionParams:
    """Speed transitions (all speeds in m/s, robot speeds).

    enter: a new command at least this far from the robot's stride speed starts a transition;
    leave: the transition ends when the stride speed is within this of the command;
    lead_up: the crank's largest lead when speeding up; lead_down_slow / lead_down_fast: its largest
    lead when slowing down, at robot speeds up to ``slow_speed`` / from ``fast_speed`` (linear
    between); down_gain in (0, 1]: the fraction of the speed error the crank is led by when slowing;
    min_down_command: a step down to a command below this is left to the ramp;
    legs_ahead_gain, legs_ahead_max: slowing to a command below ``legs_ahead_below``, the leg angles are
    those of the gait this fraction of the speed error, at most this much, above the robot's speed;
    enabled: False leaves every step to the ramp (the design before, docs/speed_range.md).
    """

    enter: float = knob(0.03, 'a new command at least this far from the stride speed starts a transition [m/s]', 0.001, 1.0)
    leave: float = knob(0.03, 'the transition hands over to the command\'s gait when the stride speed is within this of it [m/s], <= enter', 0.001, 1.0)
    lead_up: float = knob(0.2, 'largest lead of the crank\'s speed over the robot\'s when speeding up [m/s]', 0.001, 1.0)
    lead_down_slow: float = knob(0.06, 'largest lead of the crank\'s speed below the robot\'s when slowing, up to slow_speed [m/s]', 0.001, 1.0)
    lead_down_fast: float = knob(0.2, 'the same from fast_speed (linear between) [m/s]', 0.001, 1.0)
    slow_speed: float = knob(0.8, 'robot speed up to which lead_down_slow holds [m/s]', 0.01, 10.0)
    fast_speed: float = knob(1.1, 'robot speed from which lead_down_fast holds [m/s]', 0.01, 10.0)
    min_down_command: float = knob(0.6, 'a step down to a command below this is followed as a ramp [m/s]', 0.01, 10.0)
    down_gain: float = knob(0.6, 'fraction of the speed error the crank is led by when slowing [1]', 0.01, 1.0)
    legs_ahead_gain: float = knob(0.3, 'slowing below legs_ahead_below: the leg angles are the gait\'s this fraction of the speed error above the robot\'s speed [1]', 0.0, 1.0)
    legs_ahead_max: float = knob(0.1, 'the most the leg angles\' gait is ahead of the robot\'s speed [m/s]', 0.001, 1.0)
    legs_ahead_below: float = knob(0.95, 'commands below which the leg angles run ahead when slowing [m/s]', 0.01, 10.0)
    enabled: bool = knob(True, 'a /cmd_vel step starts a transition (leg angles at the robot\'s speed, the crank led towards the command); false: every step is a ramp')

    def __post_init__(self) -> None:
        for name in ("enter", "leave", "lead_up", "lead_down_slow", "lead_down_fast", "min_down_command",
                     "legs_ahead_max", "legs_ahead_below"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"TransitionParams.{name} must be > 0 m/s, got {value!r}")
        if not (math.isfinite(self.down_gain) and 0.0 < self.down_gain <= 1.0):
            raise ValueError(f"TransitionParams.down_gain must be in (0, 1], got {self.down_gain!r}")
        if not (math.isfinite(self.legs_ahead_gain) and 0.0 <= self.legs_ahead_gain <= 1.0):
            raise ValueError(f"TransitionParams.legs_ahead_gain must be in [0, 1], got {self.legs_ahead_gain!r}")
        if self.leave > self.enter:
            raise ValueError(f"TransitionParams needs leave <= enter, got leave = {self.leave!r}, "
                             f"enter = {self.enter!r} m/s")
        if not (math.isfinite(self.slow_speed) and math.isfinite(self.fast_speed)
                and 0.0 < self.slow_speed < self.fast_speed):
            raise ValueError(f"TransitionParams needs 0 < slow_speed < fast_speed, got {self.slow_speed!r}, "
                             f"{self.fast_speed!r} m/s")

    def lead_down(self, robot_speed: float) -> float:
        """The crank's lead [m/s] when slowing down at ``robot_speed`` [m/s]."""
        return float(np.interp(robot_speed, (self.slow_speed, self.fast_speed),
                               (self.lead_down_slow, self.lead_down_fast)))

    def legs_ahead(self, command: float, robot_speed: float) -> float:
        """How far [m/s] above ``robot_speed`` the gait giving the leg angles is, slowing to ``command``."""
        if command >= self.legs_ahead_below or command >= robot_speed:
            return 0.0
        return min(self.legs_ahead_gain * (robot_speed - command), self.legs_ahead_max)


@dataclass(frozen=True)
class TransitionStance:
    """One stance of a transition: the robot speed [m/s] whose gait gives the leg angles, and the one
    whose gait gives the crank speed omega."""

    legs_speed: float
    crank_speed: float


#: What :meth:`SpeedTransition.next_stance` returns when a transition has just ended: plan the
#: command's own gait.
HANDOVER = "handover"


class SpeedTransition:
    """Decides, at each touch-down, whether the next stance is a transition stance, and which."""

    def __init__(self, commanded: float, params: TransitionParams = TransitionParams()):
        self.params = params
        self._command = float(commanded)
        self.active = False
        self._restart = False
        #: Transitions started since construction.
        self.started = 0

    def new_command(self, command: float) -> bool:
        """True if ``command`` [m/s] is not the one the last transition was decided on."""
        return float(command) != self._command

    def hold(self, command: float) -> None:
        """Take ``command`` [m/s] as decided without a transition (a planned brake runs first)."""
        self._command = float(command)
        self.active = False

    def restart(self) -> None:
        """Decide again at the next touch-down, on the command in force (after a planned brake)."""
        self._restart = True

    def _start(self, command: float, stride_speed: Optional[float]) -> None:
        p = self.params
        self._command = command
        self.active = (p.enabled and stride_speed is not None and abs(command - stride_speed) >= p.enter
                       and (command > stride_speed or command >= p.min_down_command))
        self.started += int(self.active)

    def next_stance(self, command: float, stride_speed: Optional[float]):
        """At a touch-down: the command in force and the odometry's last stride speed (None: unknown).

        Returns a :class:`TransitionStance`, :data:`HANDOVER` (the transition ended: run the command's
        gait) or None (no transition, or no stride speed this time: the ramp decides)."""
        command = float(command)
        if command != self._command or self._restart:
            self._restart = False
            self._start(command, stride_speed)
        if not self.active or stride_speed is None:
            return None
        error = command - stride_speed
        if abs(error) < self.params.leave:
            self.active = False
            return HANDOVER
        p = self.params
        if error > 0:
            return TransitionStance(stride_speed, stride_speed + min(error, p.lead_up))
        lead = max(p.down_gain * error, -p.lead_down(stride_speed))
        return TransitionStance(stride_speed + p.legs_ahead(command, stride_speed), stride_speed + lead)
