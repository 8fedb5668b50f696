"""What a standalone run (``lls_sim_run run``) prints and writes: its summary, figures, verdict and video."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

from .metrics import steady_gait, write_steps_csv


def summary_lines(config, result, steps) -> list:
    """The run's last lines: the gait it ran, the real-time factor, the steady gait, and the turn if one was asked."""
    gait = result.gait
    lines = [f"gait: {result.gait_source} (v_td = {gait.speed:.3f} m/s, beta_des = "
             f"{gait.beta_des_td:.3f}/{gait.beta_des_lo:.3f} rad, omega = {gait.omega:.2f} rad/s)",
             f"{config.duration:.1f} s of robot time in {result.wall_time:.2f} s wall "
             f"({config.duration / result.wall_time:.1f}x real time with logging); "
             f"{len(steps)} steps = {len(steps) // 2} strides; "
             + (f"FAILED: {result.failure}" if result.failed else "no failure")]
    if len(steps) >= 4:
        sg = steady_gait(result)
        lines.append(f"steady gait (last {sg.n_steps} steps): mean speed {sg.mean_speed:.3f} m/s, stance "
                     f"{sg.step_period:.4f} s, stride {sg.stride_period:.4f} s, beta_td {sg.beta_td:.3f}, "
                     f"beta_lo {sg.beta_lo:.3f} rad, course {math.degrees(sg.course):.1f} deg")
        if config.yaw_rate:
            lines.append(f"turning (last {sg.n_steps} steps): mean yaw rate {sg.yaw_rate:+.4f} rad/s against "
                         f"{config.yaw_rate:+g} commanded ({sg.yaw_rate / config.yaw_rate - 1.0:+.1%}), path speed "
                         f"{sg.path_speed:.3f} m/s, radius {sg.path_speed / abs(sg.yaw_rate):.2f} m")
    return lines


def write_figures(out: Path, result, design, motors, steps, push=None) -> Optional[str]:
    """steps.csv, Figs. 8-10, the rigid-body comparison, the push figure and verdict.txt into ``out``.

    The figures need at least 8 steps; returns the motor verdict's text (None without figures).
    """
    from .plots import figure8, figure9, figure10, motor_verdict, push_figure, rigid_body_comparison, verdict_text

    write_steps_csv(out / "steps.csv", steps)
    if len(steps) < 8:
        return None
    figure8(result, out / "fig8_stride.png")
    figure9(result, motors, out / "fig9_motor_demand.png")
    figure10(result, motors, out / "fig10_motor_envelope.png")
    rigid_body_comparison(result, design, out / "rigid_body_comparison.png")
    if push is not None and not result.failed:
        push_figure(result, push, out / "push_recovery.png")
    text = verdict_text(motor_verdict(result, motors))
    (out / "verdict.txt").write_text(text + "\n")
    return text
