"""Stance pinning of the feet (the claws of paper V-C) and the LLS stance switch.

A foot is held by a MuJoCo ``connect`` equality between the foot body and the
world.  Switching ``eq_active`` alone pins the foot to the anchor stored at
compile time (see docs/mujoco-notes), so the plant (lls_plant's ``plant.c``,
``pin``) first moves the world anchor to where the foot is *now*, then
activates the constraint.

:class:`StanceSwitch` is the release mechanism of the paper (II, III): the
stance foot is released when its leg force returns to zero, and at the same
instant the other foot is pinned (no flight phase, as in the LLS). It runs in
C after every physics step (``update_stance_switch``); the classes here hold
its parameters and read its state.  The
foot's torsional spring is not modelled: the connect constraint is a pin
joint, and the foot's orientation does not enter the planar model.

:class:`ClawGrip` is the limit of the claws' hold (paper V-C, Fig. 12: "to
prevent foot slip during stance, the feet were designed with directional
claws"): the pin's constraint force, which MuJoCo solves each step, against
the grip force of :class:`.robot_params.ClawParams`. Beyond it the foot
slips and the stance is lost (in C: ``check_grip``).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Optional

import mujoco
import numpy as np

SIDES = ("left", "right")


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

    The plant checks it after each physics step (C), keeps the peak force over the stances (the grip
    the gait demands, :attr:`peak`) and, past the limit, frees both feet and records the loss
    (:meth:`loss`).
    """

    def __init__(self, grip_force: float, plant):
        if not grip_force > 0.0:
            raise ValueError(f"ClawGrip grip_force = {grip_force!r} is invalid: must be > 0 N")
        self.grip_force = float(grip_force)
        self._plant = plant

    @property
    def peak(self) -> float:
        """The largest in-plane force a planted foot took so far [N]."""
        return float(self._plant.grip_peak)

    def loss(self) -> Optional[GripLoss]:
        """The first slip since the reset, or None."""
        p = self._plant
        if not p.grip_lost:
            return None
        return GripLoss(p.grip_loss_time, SIDES[p.grip_loss_side], p.grip_loss_force, self.grip_force)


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
    """Alternating stance: one foot pinned at a time, swapped when the leg force returns to zero (in C)."""

    def __init__(self, lib, plant, params: StanceSwitchParams = StanceSwitchParams()):
        self.params = params
        self._lib, self._plant = lib, plant

    @property
    def stance(self) -> Optional[str]:
        """The pinned foot, or None."""
        side = self._plant.stance
        return None if side < 0 else SIDES[side]

    def start(self, side: str, armed: bool = False) -> None:
        """Pin ``side``'s foot where it is now (the other free), the switch armed or not."""
        self._lib.lls_plant_start_stance(ctypes.byref(self._plant), SIDES.index(side), int(armed))

    def release_all(self) -> None:
        self._lib.lls_plant_release_all(ctypes.byref(self._plant))

    def drain(self) -> list:
        """The transitions since the last drain (StanceTransition), oldest first."""
        p = self._plant
        n = p.n_transitions
        if not n:
            return []
        if p.transitions_dropped:
            raise RuntimeError(f"the plant dropped {p.transitions_dropped} stance transitions: drain every "
                               f"{len(p.transitions)} periods at least")
        out = [StanceTransition(t.time, SIDES[t.lifted], SIDES[t.planted], np.array(t.anchor[:]))
               for t in p.transitions[:n]]
        p.n_transitions = 0
        return out
