"""Linear stability of periodic gaits: Jacobian of the step map and its non-trivial eigenvalues.

The stance part of the step map does not depend on the leg-angle gains, so
we compute once per gait the **stance Jacobian** ``D`` (central finite
differences of the lift-off, 5 outputs x 6 inputs)::

    outputs: mirrored lift-off state (v, delta, theta, theta_dot) and beta^LO
    inputs : touch-down (v, delta, theta, theta_dot, beta^TD) and omega

and assemble the controlled step map's 5x5 Jacobian for any gains (c1, c2)
(eq. 2; c3 multiplies the constant beta_des and drops out)::

    J = [[ D_x            , D_beta          ],
         [ c2 dbLO/dx     , c1 + c2 dbLO/dbeta ]]

Crank-rate policy: ``omega_slope`` = d omega / d v of the crank controller.
0 means the crank keeps the gait's omega whatever happens (the paper's model
with omega a fixed parameter); the slope of the gait table's omega(speed)
means the crank re-reads omega from the table at each touch-down speed.

Trivial eigenvalues:

* **rotation**: the dynamics do not depend on the absolute yaw theta (delta
  is measured from the body axis), and the mirror S flips its sign, so
  ``J e_theta = -e_theta`` exactly: an eigenvalue **-1** (eigenvector pure
  theta).  We remove it by deleting the theta row and column (the remaining
  block has the other eigenvalues, exactly).
* **energy** (conservative LLS only, c = 0, l_dev = 0, fixed beta): the
  gaits form a family parametrised by the energy (speed), giving an
  eigenvalue **+1**; removed as the eigenvalue nearest +1.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from lls_control.leg_angle_law import LegAngleGains

from .periodic_gait import PeriodicGait
from .return_map import ReturnMap

THETA_INDEX = 2


def eigenvalues_with_heading(J: np.ndarray) -> tuple:
    """All eigenvalues of a map's Jacobian J on (v, delta, theta, ...), and the *heading* one: the
    rotation on level ground, the eigenvalue whose eigenvector leans most on theta."""
    lam, vec = np.linalg.eig(J)
    return lam, complex(lam[int(np.argmax(np.abs(vec[THETA_INDEX, :])))])


def stance_jacobian(rm: ReturnMap, gait: PeriodicGait, rel_step: float = 1e-5) -> np.ndarray:
    """5x6 central-difference Jacobian of (mirrored lift-off state, beta_LO) w.r.t. (Z, omega)."""
    rm.require_mirrored("stance_jacobian")
    x0 = np.array([gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega])
    scale = np.array([max(gait.v, 0.1), 1.0, 1.0, 10.0, 1.0, max(gait.omega, 1.0)])
    n_in = 6 if not rm.params.conservative else 5
    D = np.zeros((5, 6))

    def out(x):
        lo = rm.lift_off(x[0], x[1], x[2], x[3], x[4], x[5])
        return np.append(lo.mirrored, lo.beta_lo)

    for j in range(n_in):
        h = rel_step * scale[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        D[:, j] = (out(xp) - out(xm)) / (2.0 * h)
    return D


def step_jacobian(D: np.ndarray, gains: Optional[LegAngleGains], omega_slope: float = 0.0) -> np.ndarray:
    """5x5 Jacobian of the step map on (v, delta, theta, theta_dot, beta^TD).

    ``gains=None``: the touch-down angle is held fixed (original LLS), and the
    beta row is (0, 0, 0, 0, 1)... which we then drop (see :func:`nontrivial_eigenvalues`).
    """
    Dx = D[:, :5].copy()
    Dx[:, 0] += omega_slope * D[:, 5]
    J = np.zeros((5, 5))
    J[:4, :] = Dx[:4, :]
    if gains is None:
        J[4, 4] = 1.0
    else:
        J[4, :] = gains.c2 * Dx[4, :]
        J[4, 4] += gains.c1
    return J


@dataclass(frozen=True)
class Eigen:
    """Eigenvalues of a step-map Jacobian, split into trivial and non-trivial ones."""

    nontrivial: np.ndarray
    trivial: np.ndarray
    rotation_check: float  # |J e_theta + e_theta|: 0 if the rotational symmetry holds

    @property
    def max_abs(self) -> float:
        return float(np.max(np.abs(self.nontrivial)))

    @property
    def stable(self) -> bool:
        return self.max_abs < 1.0


def nontrivial_eigenvalues(J: np.ndarray, controlled: bool = True, conservative: bool = False) -> Eigen:
    """Remove the rotation eigenvalue (-1) and, for the conservative map, the energy one (+1)."""
    e = np.zeros(J.shape[0])
    e[THETA_INDEX] = 1.0
    rot_check = float(np.linalg.norm(J @ e + e))
    keep = [i for i in range(J.shape[0]) if i != THETA_INDEX]
    if not controlled:
        keep = [i for i in keep if i != 4]  # fixed touch-down angle: beta is a parameter
    lam = np.linalg.eigvals(J[np.ix_(keep, keep)])
    trivial = [-1.0]
    if conservative:
        i = int(np.argmin(np.abs(lam - 1.0)))
        trivial.append(complex(lam[i]).real)
        lam = np.delete(lam, i)
    return Eigen(nontrivial=lam, trivial=np.array(trivial), rotation_check=rot_check)


def gait_eigenvalues(
    rm: ReturnMap,
    gait: PeriodicGait,
    gains: Optional[LegAngleGains] = LegAngleGains(),
    omega_slope: float = 0.0,
) -> Eigen:
    """Convenience: eigenvalues of one gait's step map."""
    D = stance_jacobian(rm, gait)
    J = step_jacobian(D, gains, omega_slope)
    return nontrivial_eigenvalues(J, controlled=gains is not None, conservative=rm.params.conservative)
