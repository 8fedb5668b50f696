"""The rigid-body model on slopes: gaits along and across the fall line, the climb's design, the heading hold's settings.

Library functions behind ``lls_analysis``'s subcommands (``lls_sim.rigid_body.cli``): each takes the
subcommand's options as keyword arguments (SI units, radians, inclines in degrees as on the command
line) and returns a :class:`Report`, the JSON data and the text the command prints.
"""
from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np

from lls_control.leg_angle_law import LegAngleGains

from .report import Report


def incline(*, min_deg, max_deg, step_deg, c1, c2, crank_length, beta, delta, claw_release, out_dir) -> Report:
    """Periodic gaits up (+) and down (-) the fall line, with their energy balance."""
    from dataclasses import replace

    from .figures import plot_incline
    from .incline_gaits import continue_over_incline
    from .params import ADOPTED_CONVENTIONS, SECTION_IV_A

    for name, value in (("min_deg", min_deg), ("max_deg", max_deg)):
        if not (np.isfinite(value) and -90.0 <= value <= 90.0):
            raise ValueError(f"--{name.replace('_', '-')} must be in [-90, 90] deg, got {value!r}")
    if not min_deg <= 0.0 <= max_deg:
        raise ValueError(f"need --min-deg <= 0 <= --max-deg (the branch starts on level ground), "
                         f"got {min_deg!r}, {max_deg!r}")
    degs = np.arange(min_deg, max_deg + 1e-9, step_deg)
    gains = LegAngleGains(c1, c2)
    params = SECTION_IV_A if crank_length is None else replace(SECTION_IV_A, l_dev=crank_length)
    rows = continue_over_incline(np.radians(degs), beta, delta, params, gains=gains)
    claw = None
    if claw_release is not None:
        claw = continue_over_incline(np.radians(degs), beta, delta, params, gains=gains,
                                     conventions=replace(ADOPTED_CONVENTIONS, liftoff_on="claw"),
                                     release_angle=claw_release)
    found = [(d, r) for d, r in zip(degs, rows) if r is not None]
    lines = [f"periodic gaits at beta_des^TD = {beta} rad, delta = {delta} rad, up (+) and down (-) "
             f"the fall line; gains (c1, c2) = ({gains.c1}, {gains.c2}); crank l_dev = {params.l_dev:g} m",
             "  alpha[deg]  v[m/s]  omega  T_step  max|eig|  |heading eig|  crank[J]  damper[J]  gravity[J]"
             "  balance[J]  lateral[N s]  fore-aft[N s]  min force[N]"]
    for d, r in found:
        g, b = r.gait, r.balance
        lines.append(f"  {d:+9.2f}  {g.v:6.4f}  {g.omega:5.2f}  {g.step_period:.4f}  {r.max_eig:8.4f}  "
                     f"{abs(r.heading_eigenvalue):13.4f}  {b.crank_work:8.4f}  {b.damper_loss:9.4f}  "
                     f"{b.gravity_work:+10.4f}  {b.residual:+10.1e}  {b.lateral_impulse:+12.4f}  "
                     f"{b.fore_aft_impulse:+13.4f}  {b.min_force:+12.3f}")
    if found:
        lo, hi = found[0][0], found[-1][0]
        ends = [f"{'folds before ' if edge != end else 'grid ends at '}{end:+.2f}"
                for edge, end in ((lo, degs[0]), (hi, degs[-1]))]
        lines.append(f"gaits found from {lo:+.2f} to {hi:+.2f} deg (downhill: {ends[0]}, uphill: {ends[1]} deg)")
        pushes = all(r.balance.lateral_impulse > 0.0 for _, r in found)
        lines.append("lateral impulse: " + ("pushes away from the foot at every incline (no push-pull crossing "
                                             "with the spring leg)" if pushes else "changes sign"))
    if claw is not None:
        found_claw = [(d, r) for d, r in zip(degs, claw) if r is not None]
        lines.append(f"clawed foot released at beta^LO = {claw_release} rad (it holds tension): "
                     + (f"gaits from {found_claw[0][0]:+.2f} to {found_claw[-1][0]:+.2f} deg" if found_claw
                        else "no gait"))
        lines += [f"  {d:+9.2f}  v {r.gait.v:6.4f}  omega {r.gait.omega:5.2f}  lateral {r.balance.lateral_impulse:+.4f}"
                  f" N s  fore-aft {r.balance.fore_aft_impulse:+.4f} N s  force {r.balance.min_force:+.2f}.."
                  f"{r.balance.peak_force:+.2f} N" for d, r in found_claw]
    out = []
    if out_dir:
        out.append(str(plot_incline(rows, Path(out_dir) / "incline_gaits.png",
                                    f"rigid-body LLS on an incline, beta_des^TD = {beta}, delta = {delta}",
                                    claw, claw_release)))
        lines.append("wrote " + ", ".join(out))
    data = [{"alpha_deg": d, "gait": r.gait.as_dict(), "max_eig": r.max_eig,
             "heading_eig": abs(r.heading_eigenvalue), "balance": asdict(r.balance)} for d, r in found]
    return Report({"rows": data, "figures": out}, "\n".join(lines))


def climb_design(*, incline, crank_length, beta, delta, kick, strides, out_dir) -> Report:
    """A longer crank and a stride-level state feedback up a steep slope (docs/slopes.md)."""
    from dataclasses import replace

    from .figures import plot_stride_feedback
    from .incline_gaits import stance_balance
    from .incline import Incline
    from .return_map import ReturnMap
    from .stability import stance_jacobian
    from .stride_feedback import best_leg_angle_law, climbing_gait, design_stride_feedback, run_strides

    alpha = np.radians(incline)
    rm, gait = climbing_gait(alpha, crank_length, beta, delta)
    balance = stance_balance(rm, gait)
    feedback = design_stride_feedback(rm, gait)
    law = best_leg_angle_law(stance_jacobian(rm, gait))
    start = feedback.x_star + np.array([kick, kick, 0.0, 0.0])
    fed, held = run_strides(rm, feedback, start, 2 * strides), run_strides(rm, feedback.held(), start,
                                                                               2 * strides)
    still = run_strides(rm, feedback.held(), feedback.x_star, 2 * strides)
    p = rm.params
    robust = []
    for name, change in (("c +30 %", {"c": 1.3 * p.c}), ("c -30 %", {"c": 0.7 * p.c}), ("m +5 %", {"m": 1.05 * p.m}),
                         ("k -10 %", {"k": 0.9 * p.k}), ("I +20 %", {"I": 1.2 * p.I})):
        other = ReturnMap(replace(p, **change), rm.conventions, incline=rm.incline)
        r = run_strides(other, feedback, feedback.x_star, 2 * strides)
        robust.append({"model": name, "strides": r.strides, "failure": r.failure, "speed": float(r.states[-1, 0])})
    for deg in (incline - 1.0, incline + 1.0, incline + 2.0):
        other = ReturnMap(p, rm.conventions, incline=Incline(float(np.radians(deg)), 0.0, rm.incline.g))
        r = run_strides(other, feedback, feedback.x_star, 2 * strides)
        robust.append({"model": f"{deg:g} deg", "strides": r.strides, "failure": r.failure,
                       "speed": float(r.states[-1, 0])})
    open_eig, closed_eig = np.abs(feedback.open_loop_eigenvalues()), np.abs(feedback.closed_loop_eigenvalues())
    lines = [
        f"climbing gait at {incline:g} deg uphill, crank l_dev = {crank_length:g} m, beta_des^TD = "
        f"{beta:g} rad, delta = {delta:g} rad (rigid-body model, Section IV-A otherwise):",
        f"  v {gait.v:.4f} m/s, omega {gait.omega:.3f} rad/s, stance {gait.step_period:.4f} s",
        f"  per stance: crank {balance.crank_work:.4f} J = gravity {balance.gravity_work:.4f} J + damper "
        f"{balance.damper_loss:.4f} J (residual {balance.residual:+.1e} J); leg force peak {balance.peak_force:.2f} N "
        f"(spring compression {1e3 * balance.peak_force / p.k:.1f} mm)",
        f"  crank torque: mean {balance.crank_work / (gait.omega * gait.step_period):.3f} N m over the stance, at "
        f"most {balance.peak_force * crank_length:.3f} N m (peak force x l_dev)",
        f"  inputs held: max |eig| {open_eig.max():.3f}; from the gait itself the rounding grows until stance "
        f"{still.stances + 1} fails" if still.failure else f"  inputs held: max |eig| {open_eig.max():.3f}",
        f"  eq. (2), best over c1, c2 in [-2, 2] and d omega/d v in [-200, 200]: max |eig| {law[0]:.3f} "
        f"at (c1, c2) = ({law[1]:g}, {law[2]:g}), slope {law[3]:g}",
        f"  state feedback on (beta^TD, omega) (LQR): max |eig| {closed_eig.max():.3f}; K = "
        + np.array2string(feedback.K, precision=3, suppress_small=True).replace(chr(10), ""),
        f"  from a kick of {kick:g} in v [m/s] and delta [rad]: feedback {fed.strides} strides"
        + (f" ({fed.failure})" if fed.failure else "") + f", held {held.stances} stances"
        + (f" ({held.failure})" if held.failure else ""),
        "  the feedback on other models (from the gait): " + "; ".join(
            f"{r['model']} {r['strides']} strides at {r['speed']:.3f} m/s"
            + (f" ({r['failure']})" if r["failure"] else "") for r in robust),
    ]
    out = []
    if out_dir:
        out.append(str(plot_stride_feedback(held, fed, feedback.x_star, Path(out_dir) / "climb_design.png",
                                            f"{incline:g} deg climb, l_dev = {1e3 * crank_length:g} mm, "
                                            f"delta = {delta:g}: a kick of {kick:g} in v and delta")))
        lines.append("wrote " + ", ".join(out))
    data = {"gait": gait.as_dict(), "balance": dict(asdict(balance), residual=balance.residual),
            "held_max_eig": float(open_eig.max()),
            "leg_angle_law_best": {"max_eig": law[0], "c1": law[1], "c2": law[2], "omega_slope": law[3]},
            "feedback_max_eig": float(closed_eig.max()), "K": feedback.K, "kick": kick,
            "feedback_strides": fed.strides, "feedback_failure": fed.failure, "held_stances": held.stances,
            "held_failure": held.failure, "held_from_gait_stances": still.stances, "robustness": robust,
            "figures": out}
    return Report(data, "\n".join(lines))


def traverse(*, max_deg, heading, speed, step_deg, out_dir) -> Report:
    """Periodic strides across the fall line, touch-down angles held, and where the branch ends."""
    from lls_control.gait_table import GaitTable

    from .figures import plot_traverse
    from .traverse import analyse_traverse, level_guess, traverse_branch

    if not (np.isfinite(max_deg) and 0.0 < max_deg <= 90.0):
        raise ValueError(f"--max-deg must be in (0, 90] deg, got {max_deg!r}")
    if not np.isfinite(heading):
        raise ValueError(f"--heading must be a finite angle [deg], got {heading!r}")
    if abs(np.sin(np.radians(heading))) < 1e-9:
        raise ValueError(f"--heading {heading:g} deg runs along the fall line: use lls_analysis incline there")
    table = GaitTable.default()
    lo, hi = table.speed_range
    if not lo <= speed <= hi:
        raise ValueError(f"--speed must be in the gait table's range [{lo:.3f}, {hi:.3f}] m/s, got {speed!r}")
    level = table.lookup(speed)
    degs = np.arange(0.0, max_deg + 1e-9, step_deg)
    branch = traverse_branch(np.radians(degs), np.radians(heading), level.beta_des_td, level.speed,
                             level_guess(level))
    rows = [None if found is None else analyse_traverse(*found) for found in branch]
    found = [(d, r) for d, r in zip(degs, rows) if r is not None]
    lines = [f"periodic strides across the fall line (heading {heading:g} deg from uphill) at v = "
             f"{level.speed:.4f} m/s and beta_TD = {level.beta_des_td:.4f} +- steer rad (touch-down angles held)",
             "  alpha[deg]  delta   omega  steer[rad]  T_left  T_right  max|eig|  crank[J]  damper[J]  "
             "gravity[J]  balance[J]  push_left[N s]  push_right[N s]  uphill peak force[N]"]
    for d, r in found:
        g = r.gait
        push = r.outward_impulses
        lines.append(f"  {d:9.2f}  {g.delta:+.3f}  {g.omega:5.2f}  {g.steer:+9.4f}  {g.stance_times[0]:.4f}  "
                     f"{g.stance_times[1]:.4f}  {r.max_eig:8.4f}  {r.crank_work:8.4f}  {r.damper_loss:9.4f}  "
                     f"{r.gravity_work:+10.1e}  {r.balance_residual:+10.1e}  {push[0]:+14.4f}  {push[1]:+15.4f}  "
                     f"{r.uphill_leg[2]:20.3f}")
    if found:
        end, last = found[-1]
        push, time, peak = last.uphill_leg
        there = (f"the uphill ({last.uphill_side}) leg pushes {push:+.4f} N s outward in a {1e3 * time:.1f} ms "
                 f"stance (peak {peak:.2f} N)")
        if end >= degs[-1] - 1e-9:
            lines.append(f"strides found from 0 to {end:.2f} deg; grid ends. There {there}")
        else:
            lines.append(f"strides found from 0 to {end:.2f} deg; the branch ends (no periodic stride beyond). "
                         f"There {there}: a compressive leg only pushes the body away from its foot, and a "
                         "steeper traverse would need the uphill leg to pull")
    else:
        lines.append("no periodic stride found")
    out = []
    if out_dir and found:
        out.append(str(plot_traverse([r for _, r in found], Path(out_dir) / "traverse_gaits.png",
                                     f"rigid-body LLS across the fall line (heading {heading:g} deg), "
                                     f"v = {level.speed:.3f} m/s")))
        lines.append("wrote " + ", ".join(out))
    data = [{"alpha_deg": d, "gait": asdict(r.gait), "max_eig": r.max_eig, "crank_work": r.crank_work,
             "damper_loss": r.damper_loss, "gravity_work": r.gravity_work, "outward_impulses": r.outward_impulses,
             "left": asdict(r.left), "right": asdict(r.right)} for d, r in found]
    return Report({"rows": data, "figures": out}, "\n".join(lines))


def steer(*, heading, speed, incline) -> Report:
    """The heading hold's settings on a slope for a commanded speed (run_stack.sh --heading)."""
    from lls_control.gait_planner import initial_gait
    from lls_control.gait_table import GaitTable
    from lls_control.heading_hold import HeadingHoldParams
    from lls_control.speed_regulator import SpeedLoopParams

    from .incline import Incline
    from .traverse import traverse_hold

    if not np.isfinite(heading):
        raise ValueError(f"--heading must be a finite angle [deg], got {heading!r}")
    gait = initial_gait(GaitTable.default(), speed, SpeedLoopParams())   # ValueError outside the table
    plane = Incline(np.radians(incline), np.radians(heading))
    hold = traverse_hold(plane, gait, HeadingHoldParams())
    across = not plane.along_fall_line
    text = (f"heading hold at {speed:g} m/s (the table's {gait.speed:.3f} m/s gait) on a {incline:g} deg "
            f"incline, heading {heading:g} deg from uphill: " + (
                f"across the fall line, feed-forward {hold.feedforward:+.5f} rad (left +, right -), integral gain "
                f"{hold.integral_gain:g}" if across else "along the fall line, no steer"))
    return Report({"across": across, "feedforward": hold.feedforward, "integral_gain": hold.integral_gain,
                         "table_speed": gait.speed}, text)
