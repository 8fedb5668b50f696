"""The standalone closed loop: 50+ strides, close to the rigid-body periodic gait, push recovery, CLI.

The reference is the rigid-body model (lls_sim.rigid_body), solved here for the
same beta_des^TD and heading as the gait the robot runs, with the robot's own
parameters (RobotDesign.to_lls_params): an independent computation.
"""

import numpy as np
import pytest

from lls_sim.cli.sim_run import main
from lls_sim.mujoco_model.metrics import steady_gait, step_metrics
from lls_sim.mujoco_model.robot_params import RobotDesign
from lls_sim.mujoco_model.runner import PushSpec, RunConfig, run
from lls_sim.rigid_body.periodic_gait import find_periodic_gait
from lls_sim.rigid_body.return_map import ReturnMap

PUSH = PushSpec(time=8.0, impulse=0.05, duration=0.02)   # 0.05 N s to the left: -> 0.034 m/s lateral


@pytest.fixture(scope="module")
def steady_run():
    return run(RunConfig(speed=1.0, duration=20.0))


@pytest.fixture(scope="module")
def rigid_reference(steady_run):
    g = steady_run.gait
    rm = ReturnMap(RobotDesign().to_lls_params())
    pg = find_periodic_gait(rm, g.beta_des_td, g.delta)
    traj = rm.stance_trajectory(pg.v, pg.delta, pg.theta, pg.theta_dot, pg.beta_td, pg.omega)
    disp = traj.states[-1, :2] - traj.states[0, :2]
    return pg, float(np.hypot(*disp) / traj.lift_off.duration)


def test_runs_50_strides_without_failure(steady_run):
    assert not steady_run.failed, steady_run.failure
    steps = step_metrics(steady_run)
    assert len(steps) >= 100                                    # >= 50 strides
    assert all(0.05 < s.stance_time < 0.4 for s in steps)
    assert all(0.5 < s.beta_td < 1.45 and 0.5 < s.beta_lo < 1.45 for s in steps)
    sides = [s.side for s in steps]
    assert all(a != b for a, b in zip(sides, sides[1:]))        # strict alternation, no flight, no double stance


def test_steady_gait_is_close_to_the_rigid_body_periodic_gait(steady_run, rigid_reference):
    pg, rigid_mean_speed = rigid_reference
    sg = steady_gait(steady_run, n_steps=40)
    assert sg.mean_speed == pytest.approx(rigid_mean_speed, rel=0.15)
    assert sg.stride_period == pytest.approx(2 * pg.step_period, rel=0.15)
    # Same sign pattern of body rotation: at a left touch-down the body turns clockwise
    # (theta_dot < 0) and is rotated clockwise relative to the right touch-down; mirror for right.
    assert np.sign(pg.theta_dot) == np.sign(sg.theta_dot_td_left) == -np.sign(sg.theta_dot_td_right)
    assert np.sign(pg.theta) == np.sign(sg.theta_td_left - sg.theta_td_right)


def test_steady_left_and_right_steps_mirror_each_other(steady_run):
    steps = step_metrics(steady_run)[-40:]
    left = [s for s in steps if s.side == "left"]
    right = [s for s in steps if s.side == "right"]
    for field in ("delta_td", "theta_dot_td"):
        l, r = np.mean([getattr(s, field) for s in left]), np.mean([getattr(s, field) for s in right])
        assert l == pytest.approx(-r, rel=0.05), field            # mirror: sign flips, size equal
    for field in ("stance_time", "beta_td", "beta_lo", "speed_td"):
        l, r = np.mean([getattr(s, field) for s in left]), np.mean([getattr(s, field) for s in right])
        assert l == pytest.approx(r, rel=0.02), field


def test_lateral_push_is_recovered_within_10_strides():
    result = run(RunConfig(speed=1.0, duration=16.0, push=PUSH))
    assert not result.failed, result.failure
    steps = step_metrics(result)
    before = [s for s in steps if PUSH.time - 3.0 < s.t_td < PUSH.time]
    after = [s for s in steps if s.t_td > PUSH.time]
    v_ref = np.mean([s.speed_td for s in before])
    d_ref = np.mean([abs(s.delta_td) for s in before])
    # The push really disturbed the gait...
    assert max(abs(abs(s.delta_td) - d_ref) / d_ref for s in after[:6]) > 0.1
    # ... and from the 10th stride after it on, speed and heading are within 5 % of the steady gait.
    for s in after[20:30]:
        assert s.speed_td == pytest.approx(v_ref, rel=0.05)
        assert abs(s.delta_td) == pytest.approx(d_ref, rel=0.05)


def test_cli_writes_csv_figures_verdict_and_gif(tmp_path):
    out = tmp_path / "out"
    code = main(["run", "--speed", "1.0", "--duration", "3.5", "--plot", str(out),
                 "--video", str(out / "run.gif"), "--fps", "5"])
    assert code == 0
    for name in ("steps.csv", "fig8_stride.png", "fig9_motor_demand.png", "fig10_motor_envelope.png",
                 "verdict.txt", "run.gif"):
        assert (out / name).stat().st_size > 0, name
    header = (out / "steps.csv").read_text().splitlines()[0].split(",")
    assert {"mean_speed", "course", "stride_period", "beta_td", "beta_lo"} <= set(header)
    assert "Verdict" in (out / "verdict.txt").read_text()


def test_a_restored_snapshot_goes_on_as_the_run_would_have_to_the_bit():
    """SimLoop.snapshot / restore: 0.8 s run on from a snapshot (across the gyro's first block of 4096
    periods), after the loop ran 1.2 s elsewhere (a push, other plans, more gyro blocks), gives the same
    state and events as without it."""
    from lls_control.gait_table import GaitTable
    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.sim_loop import SimLoop
    from lls_sim.mujoco_model.gaits import gait_for_speed

    def state(loop):
        d = loop.sim.data
        return (d.qpos.tobytes(), d.qvel.tobytes(), d.act.tobytes(), loop.servo.snapshot(),
                [(e.time, e.side, e.kind) for e in loop.events], loop.servo.step_index)

    loop = SimLoop(RobotSim(), gait_for_speed(1.0, GaitTable.default())[0], table=GaitTable.default(),
                   commanded=1.0)
    loop.run_until(3600)
    snap = loop.snapshot()
    loop.run_until(4400)
    straight = state(loop)
    loop.sim.push((0.0, 20.0), 0.01)
    loop.run_until(5600)
    assert state(loop)[0] != straight[0]
    loop.restore(snap)
    assert loop.period == 3600 and loop.sim.time == pytest.approx(3.6, abs=1e-9)
    loop.run_until(4400)
    assert state(loop) == straight


@pytest.mark.parametrize("yaw_rate", [0.5, -0.5])
def test_the_robot_turns_at_the_commanded_yaw_rate(yaw_rate):
    """Issue 29's bar at 1.0 m/s (10 %): the steady yaw rate from ground truth, no fall, the speed kept."""
    result = run(RunConfig(speed=1.0, duration=15.0, record=True, yaw_rate=yaw_rate))
    assert not result.failed, result.failure
    sg = steady_gait(result)
    assert sg.yaw_rate == pytest.approx(yaw_rate, rel=0.10)
    assert sg.path_speed == pytest.approx(1.0, rel=0.03)
