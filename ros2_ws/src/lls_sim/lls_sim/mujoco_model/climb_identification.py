"""The climbing design and the identification of its stride feedback on the MuJoCo robot (docs/slopes.md).

The design (:class:`ClimbDesign`): the robot of lls_description/robot.yaml with a 30 mm
crank (eq. 1's l_dev, twice the paper's) on a 100 mm rod, running the gait
at beta_des^TD = 1.04 and delta = 0.4 rad that the rigid-body model finds on
the incline (lls_sim.rigid_body.stride_feedback.climbing_gait), with the
stance hip's yaw hold on the board (lls_control.stance_yaw_hold).

:func:`identify` makes the host's :class:`lls_control.climb_feedback.ClimbFeedback`
for one incline, on the robot itself rather than on the rigid-body model,
whose step map differs too much from the robot's for a feedback designed on
it to hold the robot (docs/slopes.md):

1. the robot's stance map with the yaw hold on: from a touch-down state x with
   inputs u, run one stance (:class:`lls_sim.mujoco_model.sim_loop.SimLoop`)
   and read the next touch-down's state (the MuJoCo ground truth);
2. its fixed point x* at the rigid-body gait's inputs u* (Newton);
3. its linearisation A, B: least squares over two-stance runs started at
   random around (x*, u*) (differences at one point would see the map's
   1 ms steps: the board sees a touch-down at its control period);
4. K: the discrete LQR (scipy's ``solve_discrete_are``, Bryson weights) of
   the map with the host's one-stance delay, z = (x_n - x*, u_n - u*),
   z_{n+1} = [[A, B], [0, 0]] z + [0; I] (u_{n+1} - u*);
5. W: the observer, least squares of x_n on what the robot measures
   (:func:`lls_control.climb_feedback.measurement`), from the same runs.

On the real robot the same steps would run on the hardware, with a motion
capture giving the ground truth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
import numpy as np
from scipy.linalg import solve_discrete_are

from lls_control.climb_feedback import MEASUREMENTS, ClimbFeedback, measurement
from lls_control.contact_events import EventKind
from lls_control.leg_odometry import LegOdometry
from lls_control.stance_yaw_hold import StanceYawReference, YawHoldGains
from lls_description.leg_geometry import LegGeometry

from .robot_params import RobotDesign
from .robot_sim import RobotSim
from .sim_loop import SimLoop
from lls_control.controller_config import ControllerConfig

#: The longest a stance of the map may take [s] before it counts as a stall.
MAX_STANCE_TIME = 0.8


@dataclass(frozen=True)
class ClimbDesign:
    """What the climbing robot changes: crank_length [m] (l_dev), rod_length [m], and its gait's
    beta_des^TD [rad] and touch-down delta [rad] (rigid-body model); yaw_hold: the stance hip's PD."""

    crank_length: float = field(default_factory=lambda: LegGeometry.of_robot(variant="climbing").crank_length)
    rod_length: float = field(default_factory=lambda: LegGeometry.of_robot(variant="climbing").rod_length)
    beta_td: float = 1.04
    delta: float = 0.4
    yaw_hold: YawHoldGains = field(default_factory=lambda: YawHoldGains(kp=1.0, kd=0.4))

    def __post_init__(self) -> None:
        if not (0.0 < self.crank_length < self.rod_length):
            raise ValueError(f"ClimbDesign: need 0 < crank_length < rod_length, got {self.crank_length!r}, "
                             f"{self.rod_length!r} m")
        if not (0.6 <= self.beta_td <= 1.45 and 0.0 < self.delta < 1.0):
            raise ValueError(f"ClimbDesign: beta_td must be in [0.6, 1.45] rad and delta in (0, 1) rad, got "
                             f"{self.beta_td!r}, {self.delta!r}")

    def robot(self, design: RobotDesign, incline: float) -> RobotDesign:
        """``design`` with this crank and rod, on an uphill plane of ``incline`` [rad]."""
        return design.replace(leg={"crank_length": self.crank_length, "rod_length": self.rod_length},
                              terrain={"incline": incline, "heading": 0.0})


@dataclass(frozen=True)
class IdentificationParams:
    """The state steps of Newton's central differences, the LQR's Bryson scales, and the runs from around
    the gait (for the map's A, B and the observer): how many, their spread around (x*, u*) (one standard
    deviation), the random seed; Newton's tolerance."""

    state_step: tuple = (2e-3, 2e-3, 2e-3, 2e-2)
    state_scale: tuple = (0.05, 0.05, 0.05, 0.5)
    input_scale: tuple = (0.05, 5.0)
    observer_runs: int = 120
    state_spread: tuple = (0.02, 0.02, 0.01, 0.1)
    input_spread: tuple = (0.01, 0.5)
    seed: int = 0
    newton_tolerance: float = 3e-3


def rigid_climbing_gait(climb: ClimbDesign, design: RobotDesign, incline: float):
    """(ReturnMap, PeriodicGait): the rigid-body model's gait of the climbing design on ``incline``."""
    from lls_sim.rigid_body.stride_feedback import climbing_gait

    return climbing_gait(incline, climb.crank_length, climb.beta_td, climb.delta,
                         params=design.to_lls_params(), gravity=design.casters.gravity)


class StanceMap:
    """The robot's stance map with the yaw hold on: touch-down state and inputs -> next touch-down state."""

    def __init__(self, robot: RobotDesign, template: ClimbFeedback, seed: int = 0):
        self.robot = robot
        self.template = template
        self.seed = seed
        self.sim = RobotSim(robot, seed=seed)
        self.geometry = robot.leg_geometry()

    def _loop(self, x, u) -> SimLoop:
        feedback = self.template.held(u=u, x=x)
        self.sim.reset(seed=self.seed)        # the same gyro noise in every run: a smooth map to differentiate
        return SimLoop(self.sim, feedback.gait(), ControllerConfig(climb=feedback))

    def _run(self, x, u, stances: int) -> tuple[list, list]:
        """Run ``stances`` stances from (x, u): the contact events, ending with the last touch-down, and the
        ground-truth state at each touch-down."""
        loop = self._loop(x, u)
        limit = int(stances * MAX_STANCE_TIME / self.robot.numerics.control_dt)
        events, states = [], []
        for _ in range(limit):
            if self.sim.grip_loss is not None:
                break
            for e in loop.tick():
                events.append(e)
                if e.kind == EventKind.TOUCHDOWN:
                    states.append(touchdown_state(self.sim, e.side))
                    if len(states) == stances:
                        return events, states
        why = self.sim.grip_loss or "no touch-down in time"
        raise RuntimeError(f"the robot did not take {stances} stances from x = {np.round(x, 4)}, "
                           f"u = {np.round(u, 4)}: {why}")

    def __call__(self, x, u) -> np.ndarray:
        """x_{n+1} from x_n and u_n."""
        return self._run(x, u, 1)[1][0]

    def observer_sample(self, x, u) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(m_2, x_1, x_2): two stances from (x, u) (both run u: the initial plans serve stances 0 and 1); the
        measurement at the second touch-down (the first stance with odometry), and the true states at the
        two touch-downs."""
        events, (x1, x2) = self._run(x, u, 2)
        odometry = LegOdometry.of_robot(self.geometry)
        stance = None
        for e in events[:-1]:
            stance = odometry.on_event(e) or stance
        last = events[-1]
        course = -x[2]                       # the gyro's zero is the start yaw, theta = x[2] (a left stance)
        return measurement(stance, last.yaw, last.side, course, u), x1, x2


def touchdown_state(sim: RobotSim, side: str) -> np.ndarray:
    """(v, delta, theta, theta_dot) of the ground truth, in the mirrored paper frame of a ``side`` stance
    (the course is the world's +x, up the fall line)."""
    gt = sim.ground_truth()
    s = 1.0 if side == "left" else -1.0
    vx, vy = gt.velocity
    return np.array([math.hypot(vx, vy), s * (math.atan2(vy, vx) - gt.yaw), s * gt.yaw, s * gt.yaw_rate])


def fixed_point(stance_map: StanceMap, x0, u, params: IdentificationParams = IdentificationParams(),
                iterations: int = 8) -> np.ndarray:
    """Newton on x = map(x, u) from x0: the iterate with the smallest residual, if below the tolerance
    (the map is smooth only to about 1e-3: the touch-down is seen at the 1 kHz control period); else
    ValueError."""
    x = np.asarray(x0, float).copy()
    h = np.asarray(params.state_step)
    best, best_residual = x, math.inf
    for _ in range(iterations):
        residual = stance_map(x, u) - x
        size = float(np.max(np.abs(residual)))
        if size < best_residual:
            best, best_residual = x, size
        if size < params.newton_tolerance / 10.0:
            break
        J = np.column_stack([(stance_map(x + dx, u) - stance_map(x - dx, u)) / (2 * h[j])
                             for j, dx in enumerate(np.diag(h))])
        x = x + np.linalg.solve(J - np.eye(4), -residual)
    if best_residual > params.newton_tolerance:
        raise ValueError(f"the robot's stance map has no fixed point near {np.round(x0, 4)} (smallest residual "
                         f"{best_residual:.2e} > {params.newton_tolerance:g})")
    return best


def fit_map(transitions) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, rms residual) of x' = c + A x + B u by least squares over (x, u, x') transitions. Fitted
    over a spread of stances rather than differenced at one point, so that the 1 ms steps in the map (a
    touch-down is seen at the control period) average out."""
    Z = np.array([np.concatenate([x, u, [1.0]]) for x, u, _ in transitions])
    X = np.array([xn for _, _, xn in transitions])
    coef, *_ = np.linalg.lstsq(Z, X, rcond=None)
    return coef[:4].T, coef[4:6].T, np.sqrt(np.mean((X - Z @ coef) ** 2, axis=0))


def delayed_lqr(A, B, state_scale, input_scale) -> np.ndarray:
    """K (2 x 6) of u_{n+1} = u* - K [x_n - x*; u_n - u*] for x_{n+1} = A x_n + B u_n (Bryson weights)."""
    n, m = B.shape
    Aa = np.block([[A, B], [np.zeros((m, n + m))]])
    Ba = np.vstack([np.zeros((n, m)), np.eye(m)])
    Q = np.diag(np.concatenate([1.0 / np.square(state_scale), np.zeros(m)]))
    R = np.diag(1.0 / np.square(input_scale))
    P = solve_discrete_are(Aa, Ba, Q, R)
    return np.linalg.solve(R + Ba.T @ P @ Ba, Ba.T @ P @ Aa)


def closed_loop_eigenvalues(A, B, K) -> np.ndarray:
    n, m = B.shape
    Aa = np.block([[A, B], [np.zeros((m, n + m))]])
    Ba = np.vstack([np.zeros((n, m)), np.eye(m)])
    return np.linalg.eigvals(Aa - Ba @ K)


def fit_observer(samples) -> tuple[np.ndarray, np.ndarray]:
    """(W, rms residual per state) of x = W^T m by least squares over (m, x) samples."""
    M = np.array([m for m, _ in samples])
    X = np.array([x for _, x in samples])
    W, *_ = np.linalg.lstsq(M, X, rcond=None)
    return W, np.sqrt(np.mean((X - M @ W) ** 2, axis=0))


def identify(incline: float, design: RobotDesign, climb: ClimbDesign = ClimbDesign(),
             params: IdentificationParams = IdentificationParams(), progress=None) -> ClimbFeedback:
    """The climb feedback for ``incline`` [rad] (uphill) on the climbing ``design``; ``progress``: an
    optional callable taking a one-line status."""
    say = progress if progress is not None else (lambda text: None)
    # the map is the gait's: an unbreakable pin, so that the grip limit is found by the runs, not here
    robot = climb.robot(design, incline).replace(claws={"grip_force": math.inf})
    rm, gait = rigid_climbing_gait(climb, robot, incline)
    reference = StanceYawReference(gait.theta, gait.theta_dot, gait.step_period)
    u_star = np.array([gait.beta_td, gait.omega])
    x_rigid = np.array([gait.v, gait.delta, gait.theta, gait.theta_dot])
    template = ClimbFeedback(incline, climb.crank_length, tuple(x_rigid), tuple(u_star), ((0.0,) * 6,) * 2,
                             ((0.0,) * 4,) * len(MEASUREMENTS), climb.yaw_hold, reference, gait.beta_lo,
                             rm.conventions.crank_phase_td)
    stance_map = StanceMap(robot, template)
    say(f"rigid-body gait {gait.v:.3f} m/s, omega {gait.omega:.2f} rad/s; the robot's fixed point ...")
    x_star = fixed_point(stance_map, x_rigid, u_star, params)
    say(f"fixed point {np.round(x_star, 4)}; runs from around it ...")
    rng = np.random.default_rng(params.seed)
    samples, transitions = [], []
    for _ in range(params.observer_runs):
        x = x_star + np.asarray(params.state_spread) * rng.standard_normal(4)
        u = u_star + np.asarray(params.input_spread) * rng.standard_normal(2)
        try:
            m2, x1, x2 = stance_map.observer_sample(x, u)
        except RuntimeError:
            continue
        samples.append((m2, x2))
        transitions += [(x, u, x1), (x1, u, x2)]
    if len(samples) < 2 * len(MEASUREMENTS):
        raise ValueError(f"only {len(samples)} of {params.observer_runs} runs from around the gait finished two "
                         "stances")
    A, B, map_rms = fit_map(transitions)
    K = delayed_lqr(A, B, np.asarray(params.state_scale), np.asarray(params.input_scale))
    W, rms = fit_observer(samples)
    say(f"open loop max |eig| {np.max(np.abs(np.linalg.eigvals(A))):.3f}, with the feedback "
        f"{np.max(np.abs(closed_loop_eigenvalues(A, B, K))):.3f}")
    notes = {"rod_length": climb.rod_length, "rigid_body_speed": float(gait.v),
             "open_loop_max_abs_eig": float(np.max(np.abs(np.linalg.eigvals(A)))),
             "closed_loop_max_abs_eig": float(np.max(np.abs(closed_loop_eigenvalues(A, B, K)))),
             "observer_rms": [float(v) for v in rms], "observer_samples": len(samples),
             "map_rms": [float(v) for v in map_rms],
             "A": A.tolist(), "B": B.tolist()}
    return replace(template, x_star=tuple(float(v) for v in x_star), gain=tuple(map(tuple, K.tolist())),
                   observer=tuple(map(tuple, W.tolist())), notes=notes)


def rigid_progress_speed(climb: ClimbDesign, design: RobotDesign, incline: float) -> float:
    """The rigid-body gait's speed of progress [m/s]: its COM displacement along the course (the mirror line
    of its left and right stances, the paper frame's forward y axis) over a stance / the stance time. It is what
    the robot's mean speed over many stances measures; the gait's touch-down speed v is larger (at
    delta = 0.4 the body zig-zags about the course)."""
    rm, gait = rigid_climbing_gait(climb, design, incline)
    tr = rm.stance_trajectory(gait.v, gait.delta, gait.theta, gait.theta_dot, gait.beta_td, gait.omega)
    return float(tr.states[-1, 1] - tr.states[0, 1]) / float(tr.t[-1])


def climb_feedback_for(incline: float, design: RobotDesign, climb: ClimbDesign = ClimbDesign(),
                       feedbacks=None, progress=None) -> ClimbFeedback:
    """The packaged feedback for ``incline`` [rad] and this crank (lls_control/data/climb_feedback.json),
    else one identified now (a few seconds; ``progress`` says so)."""
    from lls_control.climb_feedback import feedback_for, read_feedbacks

    feedbacks = read_feedbacks() if feedbacks is None else feedbacks
    try:
        return feedback_for(incline, climb.crank_length, feedbacks)
    except ValueError:
        if progress is not None:
            progress(f"no packaged climb feedback for {math.degrees(incline):g} deg: identifying one")
        return identify(incline, design, climb, progress=progress)
