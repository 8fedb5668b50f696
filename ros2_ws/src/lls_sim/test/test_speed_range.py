"""The MuJoCo robot's leg odometry against ground truth, and the speed loop closed on it (issue: speed range)."""
import math

import numpy as np
import pytest

from lls_control.contact_events import EventKind
from lls_control.leg_odometry import LegOdometry, measured_stance_turn, turn_model
from lls_control.speed_regulator import SpeedLoopParams
from lls_sim.mujoco_model.crank_slider import CrankSlider
from lls_sim.mujoco_model.metrics import steady_gait
from lls_sim.mujoco_model.robot_params import RobotDesign
from lls_control.controller_config import ControllerConfig
from lls_sim.mujoco_model.runner import RunConfig, run
from lls_sim.mujoco_model.speed_steps import strides_to_settle


def ground_truth_distance(result, t0, t1):
    """Distance the body origin covered between two times, stance by stance: the sum of the straight
    lines between the touch-downs in between (what the odometry measures; the 1 kHz path is longer by
    the lateral sway)."""
    log = result.log
    times = [t0] + [e.time for e in result.events if e.kind == EventKind.TOUCHDOWN and t0 < e.time < t1] + [t1]
    x, y = np.interp(times, log["t"], log["x"]), np.interp(times, log["t"], log["y"])
    return float(np.sum(np.hypot(np.diff(x), np.diff(y))))


def replay_odometry(result):
    """The leg odometry over the run's events (those the planner saw), as the leg_odometry node runs it."""
    odo = LegOdometry(RobotDesign().leg_geometry(), turn_model(measured_stance_turn()))
    stances = [s for s in (odo.on_event(e) for e in result.events) if s is not None]
    return odo, stances


@pytest.fixture(scope="module")
def runs():
    """20 s at 1.0 m/s with the gyro and without it (the loop closed on each one's own estimate)."""
    with_gyro = run(RunConfig(speed=1.0, duration=20.0))
    without = run(RunConfig(speed=1.0, duration=20.0), RobotDesign().replace(gyro={"enabled": False}))
    return with_gyro, without


def test_the_odometrys_crank_slider_is_the_models():
    geometry = RobotDesign().leg_geometry()
    model = CrankSlider(geometry.crank_length, geometry.rod_length)
    from lls_control.leg_odometry import leg_rest_length

    for alpha in np.linspace(0.0, 2 * math.pi, 17):
        assert leg_rest_length(geometry, alpha) == pytest.approx(float(model.rest_length(alpha, 0.14)), abs=1e-12)


@pytest.mark.parametrize("speed", [0.6, 1.4])
def test_without_gyro_the_odometry_is_within_3_percent_at_the_ends_of_the_range(speed):
    result = run(RunConfig(speed=speed, duration=20.0), RobotDesign().replace(gyro={"enabled": False}))
    assert not result.failed, result.failure
    _, stances = replay_odometry(result)
    t0, t1 = stances[0].t_td, stances[-1].t_lo
    estimated = sum(s.distance for s in stances) / (t1 - t0)
    assert abs(estimated / (ground_truth_distance(result, t0, t1) / (t1 - t0)) - 1.0) < 0.03


@pytest.mark.parametrize("which", ["gyro", "no gyro"])
def test_odometry_speed_within_3_percent_of_ground_truth_over_20_s(runs, which):
    result = runs[0 if which == "gyro" else 1]
    assert not result.failed, result.failure
    _, stances = replay_odometry(result)
    assert len(stances) > 100
    assert all(s.gyro == (which == "gyro") for s in stances)
    t0, t1 = stances[0].t_td, stances[-1].t_lo
    estimated = sum(s.distance for s in stances) / (t1 - t0)
    true = ground_truth_distance(result, t0, t1) / (t1 - t0)
    assert abs(estimated / true - 1.0) < 0.03


def test_gyro_heading_drifts_under_2_degrees_in_20_s(runs):
    result = runs[0]
    odo, stances = replay_odometry(result)
    log = result.log
    last = stances[-1]
    true_yaw = float(np.interp(last.t_lo, log["t"], log["yaw"]))
    first_yaw = float(np.interp(stances[0].t_td, log["t"], log["yaw"]))
    # The odom frame is the body frame at the first stance: compare the yaw turned since then.
    assert last.t_lo > 19.0
    assert abs(math.degrees(odo.yaw - (true_yaw - first_yaw))) < 2.0


def test_the_speed_loop_runs_the_commanded_speed_within_2_percent(runs):
    """Open loop the robot runs 7 % slow on the rigid-body table (0.928 m/s at 1.0); closed on the
    gyro odometry, the last 40 stances' ground-truth speed is within 2 % of the command."""
    assert abs(steady_gait(runs[0], 40).mean_speed - 1.0) < 0.02
    open_loop = run(RunConfig(speed=1.0, duration=12.0), controllers=ControllerConfig(
        speed_loop=SpeedLoopParams(ki=0.0, feedforward=((1.0, 1.0),))))
    assert steady_gait(open_loop, 20).mean_speed < 0.96


def test_without_gyro_the_speed_matches_within_the_odometrys_error(runs):
    result = runs[1]
    _, stances = replay_odometry(result)
    recent = stances[-40:]
    estimated = sum(s.distance for s in recent) / (recent[-1].t_lo - recent[0].t_td)
    true = steady_gait(result, 40).mean_speed
    odometry_error = estimated / true - 1.0
    assert abs(true - 1.0) < abs(odometry_error) + 0.01


#: Strides after a step of the command by which the robot is within 2 % of it: the issue's bar, 10
#: (measured 6-10 over 6 step times and 2 noise seeds: steps up by the transition of
#: lls_control.speed_transition, steps down by a planned brake, lls_control.brake_plan, and then the
#: transition; docs/speed_range.md).
SETTLED_AFTER = {(1.0, 1.3): 10, (1.3, 1.0): 10, (1.0, 0.7): 10, (0.9, 0.6): 10, (1.2, 0.9): 10}


@pytest.mark.parametrize("start, target", sorted(SETTLED_AFTER))
def test_speed_steps_settle_without_a_fall(start, target):
    """A step of the command at 6 s: every stride from SETTLED_AFTER[step] on (8 strides) runs within 2 % of
    the new command, by ground truth (the distance between left touch-downs)."""
    settled = SETTLED_AFTER[(start, target)]
    result = run(RunConfig(speed=start, duration=6.0 + 0.45 * (settled + 9), speed_steps=((6.0, target),)))
    assert not result.failed, result.failure
    tds = [e.time for e in result.events if e.kind == EventKind.TOUCHDOWN and e.side == "left" and e.time > 6.0]
    strides = list(zip(tds, tds[1:]))[settled:settled + 8]
    assert len(strides) == 8
    speeds = [ground_truth_distance(result, a, b) / (b - a) for a, b in strides]
    assert max(abs(v / target - 1.0) for v in speeds) < 0.02, speeds


def test_strides_to_settle_is_the_first_stride_from_which_all_stay_in_the_band():
    assert strides_to_settle([0.8, 0.95, 0.99, 1.01, 0.97, 0.99, 1.0], 1.0) == 5
    assert strides_to_settle([0.99, 1.01, 1.0], 1.0) == 0
    assert strides_to_settle([0.99, 1.01, 0.9], 1.0) is None
    assert strides_to_settle([], 1.0) is None


def test_the_steps_command_writes_the_csv_and_figure_and_says_how_many_strides(tmp_path, capsys):
    from lls_sim.cli.sim_run import main

    assert main(["steps", "--steps", "1.0", "1.3", "--after", "6", "--workers", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    settled = [int(line.split("after ")[1].split()[0]) for line in out.splitlines()
               if line.startswith("1 -> 1.3 m/s: settled after")]
    assert len(settled) == 1 and settled[0] <= 10, out
    assert "1 of 1 steps settled within 10 strides" in out
    assert (tmp_path / "speed_steps.png").stat().st_size > 10_000
    assert (tmp_path / "speed_steps.csv").read_text().count("\n") == 2


def test_the_steps_command_refuses_an_unpaired_speed(tmp_path, capsys):
    from lls_sim.cli.sim_run import main

    assert main(["steps", "--steps", "1.0", "1.3", "0.9", "--out", str(tmp_path)]) == 2
    assert "pairs of speeds" in capsys.readouterr().err
    assert not (tmp_path / "speed_steps.csv").exists()


def test_the_learnt_ratios_are_written_as_the_loops_feedforward_and_read_back(tmp_path):
    from lls_control.speed_regulator import FEEDFORWARD_COLUMNS, SpeedLoopParams
    from lls_control.csv_tables import read_rows
    from lls_sim.mujoco_model.speed_sweep import SpeedRow, write_learnt_feedforward

    rows = [SpeedRow(1.0, "robot", False, "", 40.0, 1.0, 120, 1.0824), SpeedRow(0.6, "robot", False, "", 40.0,
                                                                                0.6, 90, 1.1381),
            SpeedRow(0.8, "robot", True, "fell", 3.0, 0.2, 5, 1.5),               # a fall teaches nothing
            SpeedRow(0.7, "paper", False, "", 40.0, 0.7, 100, 1.2)]              # nor the paper's gains
    path = tmp_path / "ff.csv"
    write_learnt_feedforward(path, rows, 40.0, [0.6, 0.8, 1.0])
    text = path.read_text()
    assert "--duration 40 --speeds 0.6 0.8 1 --write-feedforward FILE" in text
    assert read_rows(path, FEEDFORWARD_COLUMNS, "test") == [[0.6, 1.138], [1.0, 1.082]]
    params = SpeedLoopParams(feedforward=[tuple(r) for r in read_rows(path, FEEDFORWARD_COLUMNS, "test")])
    assert params.feedforward_ratio(0.8) == pytest.approx((1.138 + 1.082) / 2)


def test_the_packaged_feedforward_is_the_loops_default():
    from lls_control.speed_regulator import SpeedLoopParams

    ff = SpeedLoopParams().feedforward
    assert ff[0] == (0.6, 1.138) and ff[-1] == (1.4, 1.091) and len(ff) == 10


def test_the_stance_turn_is_the_gyro_yaw_change_of_the_last_stances_and_round_trips_through_its_table(tmp_path):
    from types import SimpleNamespace

    from lls_control.contact_events import EventKind, LegEvent
    from lls_control.leg_odometry import STANCE_TURN_COLUMNS, write_stance_turn
    from lls_control.csv_tables import read_rows
    from lls_sim.mujoco_model.stance_turn import stance_turns

    events = []
    for k in range(6):                        # left stances turn left (+), right ones right (-): |0.05|
        side = ("left", "right")[k % 2]
        sign = 1.0 if side == "left" else -1.0
        hip = sign * 1.0                       # beta^TD = 1.0 rad on either side (hip angle = side sign x beta)
        events += [LegEvent(EventKind.TOUCHDOWN, side, 0.16 * k, hip, k, yaw=0.0),
                   LegEvent(EventKind.LIFTOFF, side, 0.16 * k + 0.15, -hip, k, yaw=sign * (0.04 + 0.01 * (k >= 2)))]
    beta, turn = stance_turns(SimpleNamespace(events=events), 4)
    assert beta == pytest.approx(1.0) and turn == pytest.approx(0.05)
    with pytest.raises(ValueError, match="6 stances with a gyro yaw, fewer than 7"):
        stance_turns(SimpleNamespace(events=events), 7)
    write_stance_turn(tmp_path / "turn.csv", [(1.0, 0.05), (1.1, 0.055)], "made by a test")
    assert read_rows(tmp_path / "turn.csv", STANCE_TURN_COLUMNS, "t") == [[1.0, 0.05], [1.1, 0.055]]
