"""Stance pinning of the feet (the claws of paper V-C) and the LLS stance switch.

A foot is held by a MuJoCo ``connect`` equality between the foot body and the
world.  Switching ``eq_active`` alone pins the foot to the anchor stored at
compile time (see docs/mujoco-notes), so :meth:`FootPin.pin` first moves the
world anchor to where the foot is *now*, then activates the constraint.

:class:`StanceSwitch` is the release mechanism of the paper (II, III): the
stance foot is released when its leg force returns to zero, and at the same
instant the other foot is pinned (no flight phase, as in the LLS).  The
foot's torsional spring is not modelled: the connect constraint is a pin
joint, and the foot's orientation does not enter the planar model.

:class:`ClawGrip` is the limit of the claws' hold (paper V-C, Fig. 12: "to
prevent foot slip during stance, the feet were designed with directional
claws"): the pin's constraint force, which MuJoCo solves each step, against
the grip force of :class:`.robot_params.ClawParams`. Beyond it the foot
slips and the stance is lost.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import mujoco
import numpy as np

_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)     # an int: comparing with the enum costs ~4 us


class FootPin:
    """The ``connect`` constraint ``<side>_foot_pin`` of one foot."""

    def __init__(self, model: mujoco.MjModel, side: str):
        self.side = side
        self._model = model
        self.eq_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"{side}_foot_pin")
        self.body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{side}_foot")
        if self.eq_id < 0 or self.body_id < 0:
            raise ValueError(f"model has no foot pin for side {side!r}")
        # The anchor in the foot's frame is its origin (set by the builder).
        if np.any(model.eq_data[self.eq_id, 0:3] != 0.0):
            raise ValueError(f"{side}_foot_pin must be anchored at the foot body's origin")

    def is_pinned(self, data: mujoco.MjData) -> bool:
        return bool(data.eq_active[self.eq_id])

    def anchor(self) -> np.ndarray:
        """World position the foot is pinned to (valid while pinned)."""
        return self._model.eq_data[self.eq_id, 3:6].copy()

    def pin(self, data: mujoco.MjData) -> np.ndarray:
        """Pin the foot where it is now; returns the world anchor.

        After ``mj_step`` the body poses in ``data.xpos`` are those of the
        previous step, so the kinematics are refreshed first.
        """
        mujoco.mj_kinematics(self._model, data)
        self._model.eq_data[self.eq_id, 3:6] = data.xpos[self.body_id]
        data.eq_active[self.eq_id] = 1
        return self.anchor()

    def release(self, data: mujoco.MjData) -> None:
        data.eq_active[self.eq_id] = 0

    def constraint_row(self, data: mujoco.MjData) -> int:
        """Index of the pin's first constraint row in MuJoCo's ``efc_*`` arrays, or -1 if the last step
        did not hold it (not pinned, or pinned since). Equality rows come first, in equality order,
        three per active ``connect``. (Plain ints: this runs after every physics step.)"""
        row = 3 * sum(data.eq_active[:self.eq_id].tolist())
        if row + 2 < data.nefc and data.efc_type[row] == _EQUALITY and data.efc_id[row] == self.eq_id:
            return row
        return -1

    def force(self, data: mujoco.MjData) -> tuple[float, float]:
        """In-plane force (x, y) [N] the pin took in the last step, world frame; (0, 0) if it held none.

        The sign is MuJoCo's, of the constraint on the foot; its magnitude is what the claws must hold.
        """
        row = self.constraint_row(data)
        if row < 0:
            return 0.0, 0.0
        fx, fy = data.efc_force[row:row + 2].tolist()
        return fx, fy


@dataclass(frozen=True)
class GripLoss:
    """The claws of the ``side`` foot let go at ``time`` [s]: the pin took ``force`` [N] > ``limit``."""

    time: float
    side: str
    force: float
    limit: float

    def __str__(self) -> str:
        return (f"grip lost: the {self.side} foot slipped at {self.time:.3f} s, "
                f"{self.force:.2f} N in the plane > the claws' {self.limit:.2f} N (claws.grip_force)")


class ClawGrip:
    """The claws' hold on the ground: the planted foot's in-plane force against ``grip_force`` [N].

    :meth:`check` after each physics step keeps the peak force over the stances (the grip the gait
    demands) and returns a :class:`GripLoss` where the force passes the limit.
    """

    def __init__(self, grip_force: float):
        if not grip_force > 0.0:
            raise ValueError(f"ClawGrip grip_force = {grip_force!r} is invalid: must be > 0 N")
        self.grip_force = float(grip_force)
        self.peak = 0.0

    def reset(self) -> None:
        self.peak = 0.0

    def check(self, time: float, data: mujoco.MjData, pin: FootPin) -> Optional[GripLoss]:
        fx, fy = pin.force(data)
        force = math.hypot(fx, fy)
        if force > self.peak:
            self.peak = force
        if force > self.grip_force:
            return GripLoss(time, pin.side, force, self.grip_force)
        return None


@dataclass(frozen=True)
class StanceSwitchParams:
    """Lift-off detection of the release mechanism.

    The stance leg lifts off when its force (compression positive) drops to
    ``liftoff_force`` or below, once it has exceeded ``arming_force`` in this
    stance (a leg touches down unloaded, so the zero at touch-down must not count).
    """

    arming_force: float = 0.5
    liftoff_force: float = 0.0

    def __post_init__(self) -> None:
        if not self.arming_force > self.liftoff_force:
            raise ValueError(f"StanceSwitchParams.arming_force = {self.arming_force} must be > "
                             f"liftoff_force = {self.liftoff_force} N")


@dataclass(frozen=True)
class StanceTransition:
    """A lift-off of ``lifted`` and simultaneous touch-down of ``planted`` at ``time``."""

    time: float
    lifted: str
    planted: str
    anchor: np.ndarray


class StanceSwitch:
    """Alternating stance: one foot pinned at a time, swapped when the leg force returns to zero."""

    def __init__(self, pins: dict, params: StanceSwitchParams = StanceSwitchParams()):
        self.pins = pins
        self.params = params
        self.stance: Optional[str] = None
        self._armed = False

    def start(self, data: mujoco.MjData, side: str, armed: bool = False) -> None:
        for pin in self.pins.values():
            pin.release(data)
        self.pins[side].pin(data)
        self.stance = side
        self._armed = armed

    def release_all(self, data: mujoco.MjData) -> None:
        for pin in self.pins.values():
            pin.release(data)
        self.stance = None

    def update(self, time: float, data: mujoco.MjData, leg_force: dict) -> Optional[StanceTransition]:
        """Check the stance leg's force; swap feet at lift-off.  Call after every physics step."""
        if self.stance is None:
            return None
        force = leg_force[self.stance]
        if not self._armed:
            self._armed = force > self.params.arming_force
            return None
        if force > self.params.liftoff_force:
            return None
        lifted = self.stance
        planted = "right" if lifted == "left" else "left"
        self.pins[lifted].release(data)
        anchor = self.pins[planted].pin(data)
        self.stance = planted
        self._armed = False
        return StanceTransition(time, lifted, planted, anchor)
