"""The climb test: the MuJoCo robot run up (or down) the fall line of a tilted plane, one run per incline;
with ``--heading 90`` (or -90) across it, the traverse.

``lls_sim_run climb`` (``ros2 run lls_sim lls_sim_run climb``) runs the robot
for ``--duration`` at each incline (RobotDesign.terrain) with that incline's
gait table from the rigid-body model (gaits.gait_table_for), the speed loop
on the leg odometry and the heading hold on the gyro. Each run gives, from
ground truth: whether and when it fell, the strides run, the mean speed of
its last 40 stances, the course off the fall line and the height gained;
and the speed loop's learnt ratio, the rigid-body gait's speed over the
robot's for the same gait (the two models' speed agreement); and each
motor's rms and peak torque and peak speed against its datasheet (the
paper's Figs. 9-10 per incline, plots.motor_verdict); and the largest
in-plane force a planted foot took against the claws' grip (RobotDesign.claws:
past it the foot slips, and the run ends there). An incline where the
rigid-body model has no gait is a row with that reason.

With ``--design climbing`` it runs the climbing design instead
(lls_sim.mujoco_model.climb_identification: the 30 mm crank on a 100 mm rod,
the stance hip's yaw hold, the climb's stride feedback of that incline,
packaged or identified at the start of the run); the speed is then the
gait's, and the models' agreement is the rigid-body gait's speed of progress
over the robot's mean speed. ``--grip-force`` overrides the claws' grip
(``inf``: an unbreakable pin, to find the limit beyond the grip).

The rows go to ``climb.csv`` as they come (resumable) and ``climb.png``
shows them. Runs go to the local process pool or to Dask (lls_sim.sweep).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

from ..sweep.checkpoint import CsvCheckpoint
from ..sweep.executor import run_resumable

COLUMNS = ("incline_deg", "heading_deg", "speed", "duration", "seed", "failed", "failure", "t_end", "strides",
           "mean_speed", "course_deg", "height", "loop_ratio", "crank_rms", "crank_peak", "crank_peak_rpm", "hip_rms",
           "hip_peak", "hip_peak_rpm", "motors_suffice", "grip_peak", "grip_force", "design",
           "grip_override")
#: the motor columns: rms and peak torque [N m] and peak speed [rpm] of each motor shaft (both legs)
MOTOR_COLUMNS = COLUMNS[13:19]
#: failure text of an incline where the rigid-body model has no gait (no run is made)
NO_GAIT = "no gait"
#: the designs a trial runs: lls_description/robot.yaml as it is, or the climbing design on it
DESIGNS = ("robot", "climbing")


@dataclass(frozen=True)
class ClimbTrial:
    """One run: incline [deg] (positive uphill), the running direction from the uphill fall line [deg] (0:
    up it, 90: across it, uphill on the right), commanded speed [m/s], robot time [s], noise seed, the
    design (:data:`DESIGNS`) and the claws' grip [N] (None: the design's)."""

    incline_deg: float
    heading_deg: float = 0.0
    speed: float = 1.0
    duration: float = 60.0
    seed: int = 0
    design: str = "robot"
    grip_force: Optional[float] = None

    def __post_init__(self) -> None:
        if self.design not in DESIGNS:
            raise ValueError(f"ClimbTrial.design must be one of {DESIGNS}, got {self.design!r}")
        if self.design == "climbing" and self.heading_deg != 0.0:
            raise ValueError("the climbing design runs up the fall line only (heading 0)")


def _trial_run(trial: ClimbTrial):
    """(design, result, rigid-body progress speed or NaN) of a trial; ValueError where there is no gait."""
    from .robot_params import load_design
    from lls_control.controller_config import ControllerConfig
    from .runner import RunConfig, run

    alpha, heading = math.radians(trial.incline_deg), math.radians(trial.heading_deg)
    design = load_design().replace(terrain={"incline": alpha, "heading": heading})
    if trial.grip_force is not None:
        design = design.replace(claws={"grip_force": trial.grip_force})
    config = RunConfig(speed=trial.speed, duration=trial.duration, seed=trial.seed)
    if trial.design == "robot":
        return design, run(config, design), math.nan
    from .climb_identification import ClimbDesign, climb_feedback_for, rigid_progress_speed

    climb = ClimbDesign()
    feedback = climb_feedback_for(alpha, design, climb)
    design = climb.robot(design, alpha)
    return (design, run(config, design, controllers=ControllerConfig(climb=feedback)),
            rigid_progress_speed(climb, design, alpha))


def run_climb_trial(trial: ClimbTrial) -> tuple:
    """The CSV row (COLUMNS) of one trial."""
    from .metrics import steady_gait, step_metrics
    from lls_description.motors import load_motors
    from .plots import motor_verdict

    alpha, heading = math.radians(trial.incline_deg), math.radians(trial.heading_deg)
    head = (trial.incline_deg, trial.heading_deg, trial.speed, trial.duration, trial.seed)
    try:
        design, result, rigid_speed = _trial_run(trial)
    except (ValueError, RuntimeError) as exc:
        grip = math.nan if trial.grip_force is None else trial.grip_force
        return head + (1, f"{NO_GAIT}: {exc}", 0.0, 0) + (math.nan,) * 10 + (0, math.nan, grip) + _tail(trial)
    steps = step_metrics(result)
    checks = motor_verdict(result, load_motors())
    crank, hip = checks["crank"], checks["hip"]
    mean = steady_gait(result, min(40, len(steps))).mean_speed if len(steps) >= 4 else math.nan
    ratio = result.speed_ratio if trial.design == "robot" else rigid_speed / mean
    log = result.log
    dx, dy = float(log["x"][-1] - log["x"][0]), float(log["y"][-1] - log["y"][0])
    # the uphill direction in the world (x the start direction, y left): (cos heading, -sin heading)
    height = (dx * math.cos(heading) - dy * math.sin(heading)) * math.sin(alpha)
    return head + (int(result.failed), result.failure, round(float(log["t"][-1]), 3), len(steps) // 2, mean,
                   math.degrees(math.atan2(dy, dx)), height, ratio,
                   crank.rms_torque, crank.peak_torque, crank.peak_speed_rpm, hip.rms_torque, hip.peak_torque,
                   hip.peak_speed_rpm, int(crank.suffices and hip.suffices), result.grip_peak,
                   design.claws.grip_force) + _tail(trial)


def _tail(trial: ClimbTrial) -> tuple:
    return trial.design, "" if trial.grip_force is None else trial.grip_force


@dataclass(frozen=True)
class ClimbRow:
    incline_deg: float
    speed: float
    failed: bool
    failure: str
    t_end: float
    strides: int
    mean_speed: float
    course_deg: float
    height: float
    loop_ratio: float
    #: MOTOR_COLUMNS' values: (crank rms, crank peak [N m], crank peak [rpm], hip rms, hip peak, hip peak rpm)
    motors: tuple = (math.nan,) * 6
    motors_suffice: bool = False
    #: the running direction from the uphill fall line [deg] (90: across it)
    heading_deg: float = 0.0
    #: the largest in-plane force a planted foot took [N], and the claws' grip (RobotDesign.claws) [N]
    grip_peak: float = math.nan
    grip_force: float = math.inf
    #: the design run (:data:`DESIGNS`)
    design: str = "robot"

    @classmethod
    def of(cls, row: dict) -> "ClimbRow":
        return cls(float(row["incline_deg"]), float(row["speed"]), bool(int(row["failed"])), row["failure"],
                   float(row["t_end"]), int(row["strides"]), float(row["mean_speed"]), float(row["course_deg"]),
                   float(row["height"]), float(row["loop_ratio"]), tuple(float(row[c]) for c in MOTOR_COLUMNS),
                   bool(int(row["motors_suffice"])), float(row["heading_deg"]), float(row["grip_peak"]),
                   float(row["grip_force"]), row.get("design") or "robot")

    @property
    def rigid_speed(self) -> float:
        """The rigid-body model's speed for the robot's gait [m/s]: the table gait's (command x the loop's
        ratio) for the robot design, the gait's speed of progress for the climbing design."""
        return (self.speed if self.design == "robot" else self.mean_speed) * self.loop_ratio

    @property
    def has_gait(self) -> bool:
        return not self.failure.startswith(NO_GAIT)

    @property
    def model_agreement(self) -> float:
        """Robot speed / rigid-body speed for the same gait - 1 (the speed loop's ratio inverted)."""
        return 1.0 / self.loop_ratio - 1.0

    def line(self) -> str:
        if not self.has_gait:
            return f"{self.incline_deg:+.1f} deg: {self.failure}"
        state = f"FELL at {self.t_end:.1f} s ({self.failure})" if self.failed else f"{self.t_end:.0f} s, no fall"
        crank_rms, crank_peak, crank_rpm = self.motors[:3]
        at = f"at {self.speed:.2f} m/s" if self.design == "robot" else "(climbing design)"
        return (f"{self.incline_deg:+.1f} deg {at}: {self.strides} strides, {state}; mean "
                f"{self.mean_speed:.3f} m/s, course {self.course_deg:+.1f} deg off the start direction, height "
                f"{self.height:+.2f} m; robot / rigid-body speed {100 * self.model_agreement:+.1f} %; crank motor "
                f"{1e3 * crank_rms:.1f} mN m rms, {1e3 * crank_peak:.0f} peak, {crank_rpm:.0f} rpm peak: motors "
                f"{'suffice' if self.motors_suffice else 'do NOT suffice'}; feet {self.grip_peak:.1f} N peak "
                f"against the claws' {self.grip_force:.1f} N")


def climb_sweep(inclines: Sequence[float], speed: float, duration: float, out_dir,
                workers: Optional[int] = None, scheduler: Optional[str] = None, progress=None,
                seed: int = 0, heading: float = 0.0, design: str = "robot",
                grip_force: Optional[float] = None) -> list:
    """Run (or resume) the climb test into ``out_dir``/climb.csv; the ClimbRows by incline. ``heading``
    [deg]: the running direction from the uphill fall line (90: the traverse, uphill on the right);
    ``design`` and ``grip_force``: as :class:`ClimbTrial`."""
    trials = [ClimbTrial(float(a), float(heading), float(speed), float(duration), seed, design, grip_force)
              for a in inclines]
    checkpoint = CsvCheckpoint(Path(out_dir) / "climb.csv", COLUMNS)
    for i, trial in enumerate(trials):        # a resumed file must hold this sweep's runs, not another's
        if checkpoint.done(i) and _trial_of(checkpoint.rows[i]) != trial:
            raise ValueError(f"{checkpoint.path} holds another climb test's runs (row {i}: "
                             f"{_trial_of(checkpoint.rows[i])}, asked {trial}): use another --out or delete it")
    rows = run_resumable(run_climb_trial, [(t,) for t in trials], checkpoint, "climb", progress, workers,
                         scheduler, unit="run")
    return sorted((ClimbRow.of(row) for row in rows), key=lambda r: r.incline_deg)


def _trial_of(row: dict) -> ClimbTrial:
    override = row.get("grip_override") or ""
    return ClimbTrial(float(row["incline_deg"]), float(row["heading_deg"]), float(row["speed"]),
                      float(row["duration"]), int(row["seed"]), row.get("design") or "robot",
                      float(override) if override else None)


def summary_lines(rows: Sequence[ClimbRow], bar_strides: int = 60) -> list:
    """The steepest incline climbed (``bar_strides`` without a fall) and why the next one was not."""
    up = [r for r in rows if r.incline_deg > 0.0]
    climbed = [r for r in up if r.has_gait and not r.failed and r.strides >= bar_strides]
    best = max(climbed, key=lambda r: r.incline_deg, default=None)
    what = "climb" if all(r.heading_deg == 0.0 for r in rows) else "slope"
    lines = [f"steepest {what}: {best.incline_deg:g} deg ({best.strides} strides without a fall)" if best
             else f"steepest {what}: none"]
    beyond = [r for r in up if best is None or r.incline_deg > best.incline_deg]
    if beyond:
        r = min(beyond, key=lambda r: r.incline_deg)
        if not r.has_gait:
            reason = r.failure
        elif r.failed:
            reason = f"fell at {r.t_end:.1f} s: {r.failure}"
        else:
            reason = f"{r.strides} strides in {r.t_end:.0f} s, under {bar_strides}"
        lines.append(f"next, {r.incline_deg:g} deg: {reason}")
    return lines
