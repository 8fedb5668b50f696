"""Figures 8, 9 and 10 of the paper from a closed-loop run, and the motor verdict.

* Fig. 8: one steady stride: fore-aft and lateral force and velocity, body
  angle, and the COM path over several strides.
* Fig. 9: crank motor and hip motor torque and speed (motor shaft) over a stride.
* Fig. 10: operating points against each motor's speed-torque envelope
  (40 V / 12 A drive) and continuous-operation region; :func:`motor_verdict`
  says whether the motors suffice.

Fore-aft / lateral are along / across the mean direction of travel of the
plotted strides (lateral positive to the left, REP-103).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from lls_control.contact_events import EventKind  # noqa: E402

from lls_description.motors import RPM_PER_RAD_S, GearedMotor, MotorSet  # noqa: E402


def steady_stride_window(result, strides_from_end: int = 2) -> tuple[float, float]:
    """(t0, t1) of a full stride (left touch-down to the next left touch-down) near the end."""
    tds = [e.time for e in result.events if e.kind == EventKind.TOUCHDOWN and e.side == "left"]
    if len(tds) < strides_from_end + 2:
        raise ValueError("not enough strides in the run for a steady stride")
    i = len(tds) - 1 - strides_from_end
    return tds[i], tds[i + 1]


def _window(log: dict, t0: float, t1: float) -> np.ndarray:
    return (log["t"] >= t0) & (log["t"] <= t1)


def _course_frame(log: dict, mask: np.ndarray):
    x, y = log["x"][mask], log["y"][mask]
    course = math.atan2(y[-1] - y[0], x[-1] - x[0])
    c, s = math.cos(course), math.sin(course)
    return course, np.array([c, s]), np.array([-s, c])


def figure8(result, path) -> Path:
    log = result.log
    t0, t1 = steady_stride_window(result)
    m = _window(log, t0, t1)
    course, fwd, lat = _course_frame(log, m)
    t = log["t"][m] - t0
    f = np.stack([log["fx"][m], log["fy"][m]], axis=1)
    v = np.stack([log["vx"][m], log["vy"][m]], axis=1)
    fig, ax = plt.subplots(3, 2, figsize=(10, 9))
    ax[0, 0].plot(t, f @ fwd)
    ax[0, 0].set_ylabel("fore-aft force [N]")
    ax[0, 1].plot(t, f @ lat)
    ax[0, 1].set_ylabel("lateral force [N] (+ left)")
    ax[1, 0].plot(t, v @ fwd)
    ax[1, 0].set_ylabel("fore-aft velocity [m/s]")
    ax[1, 1].plot(t, v @ lat)
    ax[1, 1].set_ylabel("lateral velocity [m/s]")
    ax[2, 0].plot(t, np.degrees(log["yaw"][m] - np.mean(log["yaw"][m])))
    ax[2, 0].set_ylabel("body angle - mean [deg]")
    for a in ax[:, 0].tolist() + ax[:2, 1].tolist():
        a.set_xlabel("time in stride [s]")
        for e in result.events:
            if t0 < e.time < t1 and e.kind == EventKind.TOUCHDOWN:
                a.axvline(e.time - t0, color="0.7", lw=0.8)
    wide = (log["t"] >= t0 - 4 * (t1 - t0)) & (log["t"] <= t1)
    ax[2, 1].plot(log["x"][wide], log["y"][wide])
    ax[2, 1].set_aspect("equal", adjustable="datalim")
    ax[2, 1].set_xlabel("x [m]")
    ax[2, 1].set_ylabel("y [m]")
    ax[2, 1].set_title("COM path, 5 strides")
    fig.suptitle(f"Fig. 8: a steady stride of the MuJoCo robot (t = {t0:.2f} s, course {math.degrees(course):.1f} deg)")
    fig.tight_layout()
    return _save(fig, path)


def motor_shaft_demand(log: dict, motors: MotorSet, joint_index: int):
    """(motor torque [N m], motor speed [rpm]) time series of one joint (0..3: lh, lc, rh, rc)."""
    gm = motors.hip if joint_index in (0, 2) else motors.crank
    torque = np.asarray(gm.motor_torque(log["tau"][:, joint_index]))
    speed = np.asarray(gm.motor_speed(log["qd"][:, joint_index])) * RPM_PER_RAD_S
    return torque, speed


def figure9(result, motors: MotorSet, path) -> Path:
    log = result.log
    t0, t1 = steady_stride_window(result)
    m = _window(log, t0, t1)
    t = log["t"][m] - t0
    fig, ax = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for col, (j, name) in enumerate(((1, "crank"), (0, "hip"))):
        tau, rpm = motor_shaft_demand(log, motors, j)
        ax[0, col].plot(t, 1e3 * tau[m])
        ax[0, col].set_ylabel(f"{name} motor torque [mN m]")
        ax[1, col].plot(t, rpm[m])
        ax[1, col].set_ylabel(f"{name} motor speed [rpm]")
        ax[1, col].set_xlabel("time in stride [s]")
        ax[0, col].set_title(f"left {name}")
    fig.suptitle("Fig. 9: motor demand over a steady stride (motor shaft)")
    fig.tight_layout()
    return _save(fig, path)


@dataclass(frozen=True)
class MotorCheck:
    """Demand of one actuator over the steady part of a run, against its datasheet limits."""

    name: str
    peak_torque: float            # motor shaft [N m]
    rms_torque: float
    peak_speed_rpm: float
    continuous_torque: float
    continuous_speed_rpm: float
    peak_within_drive: bool       # every operating point inside the 40 V / 12 A envelope
    rms_within_continuous: bool
    speed_within_continuous: bool
    fraction_in_continuous: float  # share of samples inside the continuous region
    peak_output_torque: float     # gearhead output [N m]
    output_within_gearhead: bool  # below the gearhead's intermittent torque

    @property
    def suffices(self) -> bool:
        return self.peak_within_drive and self.rms_within_continuous and self.speed_within_continuous \
            and self.output_within_gearhead


def _check(name: str, gm: GearedMotor, tau_out: np.ndarray, qd: np.ndarray) -> MotorCheck:
    tau_m = np.asarray(gm.motor_torque(tau_out))
    rpm = np.abs(np.asarray(gm.motor_speed(qd))) * RPM_PER_RAD_S
    lo, hi = gm.torque_limits(qd)
    inside = (tau_out <= hi + 1e-9) & (tau_out >= lo - 1e-9)
    cont_t, cont_s = gm.continuous_torque(), gm.continuous_speed_rpm()
    in_cont = (np.abs(tau_m) <= cont_t) & (rpm <= cont_s)
    rms = float(np.sqrt(np.mean(tau_m ** 2)))
    # A sample pinned at the envelope means the drive saturated; count it as outside.
    saturated = np.isclose(tau_out, hi, rtol=0, atol=1e-6) | np.isclose(tau_out, lo, rtol=0, atol=1e-6)
    return MotorCheck(
        name=name, peak_torque=float(np.max(np.abs(tau_m))), rms_torque=rms, peak_speed_rpm=float(np.max(rpm)),
        continuous_torque=cont_t, continuous_speed_rpm=cont_s,
        peak_within_drive=bool(np.all(inside & ~saturated)), rms_within_continuous=rms <= cont_t,
        speed_within_continuous=float(np.max(rpm)) <= cont_s, fraction_in_continuous=float(np.mean(in_cont)),
        peak_output_torque=float(np.max(np.abs(tau_out))),
        output_within_gearhead=float(np.max(np.abs(tau_out))) <= gm.gearhead.max_intermittent_torque,
    )


def motor_verdict(result, motors: MotorSet, settle_time: float = 2.0) -> dict:
    """MotorCheck per actuator (both legs pooled) over the run after ``settle_time`` (after half of a run
    that ended before it)."""
    log = result.log
    m = log["t"] >= min(settle_time, 0.5 * float(log["t"][-1]))
    out = {}
    for name, cols, gm in (("crank", (1, 3), motors.crank), ("hip", (0, 2), motors.hip)):
        tau = np.concatenate([log["tau"][m, c] for c in cols])
        qd = np.concatenate([log["qd"][m, c] for c in cols])
        out[name] = _check(name, gm, tau, qd)
    return out


def verdict_text(checks: dict) -> str:
    lines = []
    for c in checks.values():
        lines.append(
            f"{c.name:5s} motor: peak {1e3 * c.peak_torque:.1f} mN m, rms {1e3 * c.rms_torque:.1f} mN m "
            f"(continuous {1e3 * c.continuous_torque:.1f}), peak {c.peak_speed_rpm:.0f} rpm (continuous "
            f"{c.continuous_speed_rpm:.0f}), {100 * c.fraction_in_continuous:.0f} % of the time in the continuous "
            f"region, gearhead output peak {c.peak_output_torque:.2f} N m -> "
            f"{'SUFFICES' if c.suffices else 'DOES NOT SUFFICE'}")
    ok = all(c.suffices for c in checks.values())
    lines.append("Verdict: the motors suffice, as the paper claims." if ok else
                 "Verdict: the motors do NOT suffice for this gait.")
    return "\n".join(lines)


def figure10(result, motors: MotorSet, path, settle_time: float = 2.0) -> Path:
    log = result.log
    m = log["t"] >= settle_time
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    for ax, (name, cols, gm) in zip(axes, (("crank", (1, 3), motors.crank), ("hip", (0, 2), motors.hip))):
        for volts, style in ((gm.drive.voltage, "-"), (gm.motor.nominal_voltage, "--")):
            tq, sp = gm.envelope_curve(volts)
            ax.plot(1e3 * tq, sp, "k" + style, lw=1, label=f"{volts:.0f} V, {gm.drive.current:.0f} A limit")
        ct, cs = gm.continuous_torque(), gm.continuous_speed_rpm()
        ax.add_patch(plt.Rectangle((0, 0), 1e3 * ct, cs, color="tab:green", alpha=0.2, label="continuous region"))
        for c in cols:
            tau, rpm = motor_shaft_demand(log, motors, c)
            ax.plot(1e3 * np.abs(tau[m]), np.abs(rpm[m]), ".", ms=1.5, alpha=0.4,
                    label="left" if c < 2 else "right")
        ax.set_xlabel("motor torque [mN m]")
        ax.set_ylabel("motor speed [rpm]")
        ax.set_xlim(0, 1e3 * gm.motor.torque_constant * gm.drive.current * 1.05)
        ax.set_ylim(0, 1.1 * gm.motor.speed_constant_rpm_per_v * gm.drive.voltage)
        ax.set_title(f"{name}: {gm.motor.name.split(',')[0]} + {gm.gearhead.name.split(',')[0]} "
                     f"{gm.ratio:.3g}:1")
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle("Fig. 10: operating points vs. speed-torque envelope (|torque|, |speed|, motor shaft)")
    fig.tight_layout()
    return _save(fig, path)


def friction_figure(rows, path) -> Path:
    """Caster friction sweep: rows of (mu, mean speed, stance time, strides, failed)."""
    rows = sorted(rows)
    mu = [r[0] for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    ax[0].plot(mu, [r[1] for r in rows], "o-")
    ax[0].set_xlabel("caster friction coefficient")
    ax[0].set_ylabel("steady mean speed [m/s]")
    ax[1].plot(mu, [r[2] for r in rows], "o-")
    ax[1].set_xlabel("caster friction coefficient")
    ax[1].set_ylabel("stance time [s]")
    for r in rows:
        if r[4]:
            for a in ax:
                a.axvline(r[0], color="r", alpha=0.3)
    fig.suptitle("Effect of the casters' friction (red: the gait failed)")
    fig.tight_layout()
    return _save(fig, path)


def rigid_body_comparison(result, design, path) -> Path:
    """One steady left stance of the robot over the rigid-body model's periodic left stance.

    The rigid-body gait is solved (lls_sim.rigid_body) for the robot's design and the same
    beta_des^TD and heading as the gait the robot runs; compared are frame-free quantities:
    speed, compressive leg force, body yaw relative to touch-down, versus time since touch-down.
    """
    from lls_sim.rigid_body.periodic_gait import find_periodic_gait
    from lls_sim.rigid_body.return_map import ReturnMap

    rm = ReturnMap(design.to_lls_params())
    g = result.gait
    pg = find_periodic_gait(rm, g.beta_des_td, g.delta)
    tr = rm.stance_trajectory(pg.v, pg.delta, pg.theta, pg.theta_dot, pg.beta_td, pg.omega)
    events = result.events
    tds = [e for e in events if e.kind == EventKind.TOUCHDOWN and e.side == "left"]
    los = [e for e in events if e.kind == EventKind.LIFTOFF and e.side == "left"]
    td = tds[-3]
    lo = next(e for e in los if e.step_index == td.step_index)
    log = result.log
    m = _window(log, td.time, lo.time)
    t = log["t"][m] - td.time
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    ax[0].plot(tr.t, np.hypot(tr.states[:, 3], tr.states[:, 4]), "k--", label="rigid body")
    ax[0].plot(t, np.hypot(log["vx"][m], log["vy"][m]), label="MuJoCo robot")
    ax[0].set_ylabel("speed [m/s]")
    ax[1].plot(tr.t, tr.force[:, 2], "k--")
    ax[1].plot(t, log["f_left"][m])
    ax[1].set_ylabel("leg force, compressive [N]")
    ax[2].plot(tr.t, np.degrees(tr.states[:, 2] - tr.states[0, 2]), "k--")
    ax[2].plot(t, np.degrees(log["yaw"][m] - log["yaw"][m][0]))
    ax[2].set_ylabel("body angle - at touch-down [deg]")
    for a in ax:
        a.set_xlabel("time since left touch-down [s]")
    ax[0].legend(fontsize=8)
    fig.suptitle(f"A steady left stance vs the rigid-body periodic gait (beta_des = {g.beta_des_td:.3f} rad, "
                 f"delta = {g.delta:.2f} rad)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def push_figure(result, push, path) -> Path:
    """Per-step touch-down speed and |heading| around a lateral push, with the 5 % band."""
    from .metrics import step_metrics

    steps = step_metrics(result)
    before = [st for st in steps if push.time - 3.0 < st.t_td < push.time]
    v_ref = np.mean([st.speed_td for st in before])
    d_ref = np.mean([abs(st.delta_td) for st in before])
    t = np.array([st.t_td for st in steps])
    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax[0].plot(t, [st.speed_td for st in steps], ".-")
    ax[0].axhspan(0.95 * v_ref, 1.05 * v_ref, color="tab:green", alpha=0.2)
    ax[0].set_ylabel("speed at touch-down [m/s]")
    ax[1].plot(t, [abs(st.delta_td) for st in steps], ".-")
    ax[1].axhspan(0.95 * d_ref, 1.05 * d_ref, color="tab:green", alpha=0.2)
    ax[1].set_ylabel("|heading delta| at TD [rad]")
    ax[2].plot(t, np.degrees([st.course for st in steps]), ".-")
    ax[2].set_ylabel("course of the step [deg]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.axvline(push.time, color="r", lw=1)
        a.axvline(push.time + 20 * np.mean([st.stance_time for st in before]), color="0.5", ls="--", lw=1)
    fig.suptitle(f"Lateral push {push.impulse} N s at t = {push.time} s (red); dashed: 10 strides later; "
                 "green: +-5 % of the steady gait", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def speed_range_figure(rows, path, band: float = 0.02) -> Path:
    """Mean speed against commanded speed per gain set (lls_sim.mujoco_model.speed_sweep.SpeedRow), falls marked."""
    fig, ax = plt.subplots(1, 2, figsize=(10, 4.2))
    speeds = sorted({r.commanded for r in rows})
    lo, hi = speeds[0] - 0.05, speeds[-1] + 0.05
    ax[0].plot([lo, hi], [lo, hi], color="0.6", lw=0.8, label="command")
    ax[0].fill_between([lo, hi], [lo * (1 - band), hi * (1 - band)], [lo * (1 + band), hi * (1 + band)],
                       color="0.9", label=f"+-{100 * band:g} %")
    styles = {"robot": ("o-", "C0", "robot gains (scheduled)"), "paper": ("s--", "C1", "paper (0.18, -0.02)")}
    for gains in [g for g in styles if any(r.gains == g for r in rows)]:
        mark, color, label = styles[gains]
        mine = sorted((r for r in rows if r.gains == gains), key=lambda r: r.commanded)
        ok = [r for r in mine if not r.failed]
        ax[0].plot([r.commanded for r in ok], [r.mean_speed for r in ok], mark, color=color, label=label)
        ax[1].plot([r.commanded for r in ok], [100 * r.error for r in ok], mark, color=color, label=label)
        fell = [r for r in mine if r.failed]
        if fell:
            ax[0].plot([r.commanded for r in fell], [r.commanded for r in fell], "x", color=color, ms=10, mew=2,
                       label=f"{gains}: fell")
            for r in fell:
                ax[0].annotate(f"{r.t_end:.0f} s", (r.commanded, r.commanded), textcoords="offset points",
                               xytext=(4, -12), fontsize=7, color=color)
    ax[0].set_xlabel("commanded speed [m/s]")
    ax[0].set_ylabel("mean speed, last 40 stances [m/s] (ground truth)")
    ax[0].legend(fontsize=7, loc="upper left")
    ax[1].axhspan(-100 * band, 100 * band, color="0.9")
    ax[1].axhline(0.0, color="0.6", lw=0.8)
    ax[1].set_xlabel("commanded speed [m/s]")
    ax[1].set_ylabel("mean speed / command - 1 [%]")
    duration = max(r.t_end for r in rows)
    fig.suptitle(f"The MuJoCo robot across its speed range: {duration:.0f} s runs, speed loop on the leg odometry "
                 "(x: fell, at the time marked)")
    fig.tight_layout()
    return _save(fig, path)


def speed_steps_figure(rows, path, band: float = 0.02, bar: int = 10) -> Path:
    """Stride speed / new command against the strides since a step of the command, one line per step
    (lls_sim.mujoco_model.speed_steps.StepRow), the band and the bar marked, falls crossed."""
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for axis, up in ((ax[0], True), (ax[1], False)):
        axis.axhspan(100 * -band, 100 * band, color="0.9", label=f"+-{100 * band:g} %")
        axis.axvline(bar, color="0.5", ls=":", lw=1.0, label=f"{bar} strides")
        for i, r in enumerate([row for row in rows if (row.target > row.start) == up]):
            error = [100 * (v / r.target - 1.0) for v in r.speeds]
            state = "fell" if r.failed else (f"{r.settled}" if r.settled is not None else "not settled")
            line, = axis.plot(range(len(error)), error, ".-", color=f"C{i}", lw=1.0, ms=3,
                              label=f"{r.label}: {state}")
            if r.failed and error:
                axis.plot(len(error) - 1, error[-1], "x", color=line.get_color(), ms=10, mew=2)
        axis.set_xlabel("strides since the step")
        axis.set_title("steps up" if up else "steps down", fontsize=9)
        axis.legend(fontsize=7, loc="lower right" if up else "upper right")
    ax[0].set_ylabel("stride speed / new command - 1 [%] (ground truth)")
    ax[0].set_ylim(-40, 55)
    fig.suptitle("Speed steps of the MuJoCo robot: the strides each took to settle within the band (legend)")
    fig.tight_layout()
    return _save(fig, path)


def climb_figure(rows, motors: MotorSet, path, bar_strides: int = 60) -> Path:
    """The climb test (lls_sim.mujoco_model.climb.ClimbRow): top, speed of both models, strides run and
    course against incline, falls crossed; bottom, what could stop it: each motor's rms and peak torque and
    peak speed against its datasheet (Figs. 9-10 per incline), and the feet's peak force against the
    claws' grip; inclines without a rigid-body gait shaded."""
    fig = plt.figure(figsize=(15, 8))
    grid = fig.add_gridspec(2, 12)
    ax = np.array([[fig.add_subplot(grid[0, 4 * i:4 * i + 4]) for i in range(3)] + [None],
                   [fig.add_subplot(grid[1, 3 * i:3 * i + 3]) for i in range(4)]], dtype=object)
    run = [r for r in rows if r.has_gait]
    ok = [r for r in run if not r.failed]
    fell = [r for r in run if r.failed]
    none = [r.incline_deg for r in rows if not r.has_gait]
    deg = [r.incline_deg for r in run]
    top = ax[0]
    climbing = any(r.design == "climbing" for r in rows)
    top[0].plot([r.incline_deg for r in ok], [r.mean_speed for r in ok], "o-", color="C0",
                label=f"MuJoCo robot ({'climb feedback' if climbing else 'speed loop'}, ground truth)")
    top[0].plot(deg, [r.rigid_speed for r in run], "s--", color="C1", label="rigid-body model, the same gait")
    marked = [r for r in fell if math.isfinite(r.rigid_speed) or r.design == "robot"]
    if marked:
        top[0].plot([r.incline_deg for r in marked],
                    [r.rigid_speed if math.isfinite(r.rigid_speed) else r.speed for r in marked], "x", color="C3",
                    ms=10, mew=2, label="fell")
    top[0].set_ylabel("speed [m/s]")
    top[1].bar(deg, [r.strides for r in run], width=0.35, color=["C3" if r.failed else "C0" for r in run])
    top[1].plot([r.incline_deg for r in fell], [r.strides for r in fell], "x", color="C3", ms=10, mew=2)
    top[1].axhline(bar_strides, color="0.4", ls=":", label=f"{bar_strides} strides")
    top[1].set_ylabel("strides run (red: fell)")
    top[2].plot(deg, [r.course_deg for r in run], "o-", color="C2")
    top[2].axhline(0.0, color="0.6", lw=0.8)
    top[2].set_ylabel("course off the start direction [deg]")
    top[0].legend(fontsize=7)
    top[1].legend(fontsize=7)
    bottom = ax[1]
    for axis, (name, gm, i) in zip(bottom[:2], (("crank", motors.crank, 0), ("hip", motors.hip, 3))):
        axis.plot(deg, [1e3 * r.motors[i] for r in run], "o-", color="C0", label="rms torque")
        axis.plot(deg, [1e3 * r.motors[i + 1] for r in run], "s--", color="C1", label="peak torque")
        axis.axhline(1e3 * gm.continuous_torque(), color="tab:green", label="continuous rating")
        axis.axhline(1e3 * gm.motor.torque_constant * gm.drive.current, color="k", ls=":",
                     label=f"drive limit ({gm.drive.current:.0f} A)")
        axis.set_ylabel(f"{name} motor torque [mN m]")
        axis.legend(fontsize=7)
    for name, gm, i, style in (("crank", motors.crank, 2, "o-"), ("hip", motors.hip, 5, "s--")):
        bottom[2].plot(deg, [r.motors[i] for r in run], style, label=f"{name} peak speed")
    bottom[2].axhline(motors.crank.continuous_speed_rpm(), color="tab:green", label="continuous speed")
    bottom[2].set_ylabel("motor speed [rpm]")
    bottom[2].legend(fontsize=7)
    bottom[3].plot(deg, [r.grip_peak for r in run], "o-", color="C0", label="peak foot force (planted)")
    grips = sorted({r.grip_force for r in run if np.isfinite(r.grip_force)})
    for grip in grips:
        bottom[3].axhline(grip, color="k", ls=":", label=f"claws' grip ({grip:.1f} N)")
    bottom[3].set_ylabel("in-plane foot force [N]")
    bottom[3].legend(fontsize=7)
    for axis in filter(None, ax.flat):
        for d in none:
            axis.axvspan(d - 0.25, d + 0.25, color="0.85", lw=0)
        axis.set_xlabel("incline [deg] (positive: uphill)")
    duration = max((r.t_end for r in run), default=0.0)
    headings = sorted({r.heading_deg for r in rows})
    where = ("up the fall line" if headings == [0.0] else
             f"{', '.join(f'{h:g}' for h in headings)} deg from the uphill fall line")
    what = "the climbing design (30 mm crank, stance yaw hold, climb feedback)" if climbing else "the robot"
    fig.suptitle(f"Climb test of {what}: {duration:.0f} s runs {where} (grey: no rigid-body gait at that incline)")
    fig.tight_layout()
    return _save(fig, path)
