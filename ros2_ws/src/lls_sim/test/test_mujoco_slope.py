"""The MuJoCo robot on a tilted plane: gravity's in-plane part, the incline's gait table, bad input."""
import math
import subprocess
import sys

import numpy as np
import pytest

from lls_control.gait_table import GaitTable
from lls_sim.mujoco_model.robot_params import RobotDesign, TerrainParams
from lls_sim.mujoco_model.robot_sim import RobotSim
from lls_control.heading_hold import HeadingHoldParams
from lls_control.controller_config import ControllerConfig
from lls_sim.mujoco_model.runner import RunConfig, run
from lls_sim.rigid_body.gait_table_builder import incline_gait_points
from lls_sim.rigid_body.incline import Incline

G = RobotDesign().casters.gravity


def _on(deg, heading_deg=0.0):
    return RobotDesign().replace(terrain={"incline": math.radians(deg), "heading": math.radians(heading_deg)})


@pytest.mark.parametrize("heading_deg, expected", [
    (0.0, (-1.0, 0.0)),        # running uphill: gravity pulls back (-x)
    (180.0, (1.0, 0.0)),       # downhill: it pulls forward
    (90.0, (0.0, 1.0)),        # uphill is on the robot's right: gravity pulls left (+y, REP-103)
])
def test_gravity_in_the_plane_points_down_the_fall_line(heading_deg, expected):
    sim = RobotSim(_on(10.0, heading_deg))
    s = G * math.sin(math.radians(10.0))
    assert sim.model.opt.gravity == pytest.approx((expected[0] * s, expected[1] * s, 0.0), abs=1e-7)   # 9 digits in the MJCF


def test_level_ground_has_no_gravity_in_the_plane():
    assert np.all(RobotSim(RobotDesign()).model.opt.gravity == 0.0)


@pytest.mark.parametrize("terrain, name, allowed", [
    ({"incline": math.radians(91.0)}, "terrain.incline", "[-pi/2, pi/2] rad ([-90, 90] deg)"),
    ({"incline": math.nan}, "terrain.incline", "[-pi/2, pi/2] rad ([-90, 90] deg)"),
    ({"heading": math.inf}, "terrain.heading", "a finite angle"),
])
def test_bad_terrain_is_refused_with_its_name_and_range(terrain, name, allowed):
    with pytest.raises(ValueError) as err:
        RobotDesign().replace(terrain=terrain)
    assert str(err.value).startswith(name + " = ") and allowed in str(err.value)


def test_terrain_round_trips_through_yaml(tmp_path):
    d = _on(3.0, 180.0)
    d.to_yaml(tmp_path / "robot.yaml")
    assert RobotDesign.from_yaml(tmp_path / "robot.yaml").terrain == TerrainParams(math.radians(3.0), math.pi)


def test_level_incline_table_is_the_shipped_table():
    shipped = GaitTable.default().points
    built = incline_gait_points(Incline(0.0))
    assert len(built) == len(shipped)
    assert [p.speed for p in built] == pytest.approx([p.speed for p in shipped], abs=1e-9)
    assert [p.omega for p in built] == pytest.approx([p.omega for p in shipped], abs=1e-7)


def test_downhill_table_is_the_uphill_one_at_minus_alpha():
    down = incline_gait_points(Incline(math.radians(1.0), math.pi))
    minus = incline_gait_points(Incline(math.radians(-1.0)))
    assert [p.speed for p in down] == [p.speed for p in minus]


def test_a_traverse_has_no_gait_table():
    with pytest.raises(ValueError, match="fall line"):
        incline_gait_points(Incline(math.radians(2.0), math.pi / 2))


@pytest.fixture(scope="module")
def climb():
    """3 deg uphill at 1.0 m/s, 20 s: with the incline's gait table (the default), with the level one, and
    without the heading hold."""
    design = _on(3.0)
    config = RunConfig(speed=1.0, duration=20.0)
    return (run(config, design), run(config, design, table=GaitTable.default()),
            run(config, design, controllers=ControllerConfig(heading=HeadingHoldParams(gain=0.0))))


def _course_deg(result):
    log = result.log
    return math.degrees(math.atan2(log["y"][-1] - log["y"][0], log["x"][-1] - log["x"][0]))


def test_robot_climbs_three_degrees_with_the_incline_table(climb):
    r = climb[0]
    assert not r.failed, r.failure
    steps = r.steps
    assert len(steps) >= 2 * 55
    last = steps[-20:]
    distance = sum(s.mean_speed * s.stance_time for s in last)
    assert distance / sum(s.stance_time for s in last) == pytest.approx(1.0, rel=0.02)
    # it went up the plane: height gained = forward (x) travel times sin(alpha)
    assert r.log["x"][-1] - r.log["x"][0] > 10.0


def test_robot_falls_on_three_degrees_with_the_level_table(climb):
    assert climb[1].failed


def test_heading_hold_keeps_the_robot_on_the_fall_line(climb):
    """Uphill the heading is unstable (docs/slopes.md): without the hold the robot turns off the fall line."""
    held, free = climb[0], climb[2]
    assert not free.failed, free.failure
    assert abs(_course_deg(held)) < 6.0
    assert abs(_course_deg(free)) > 12.0


@pytest.fixture(scope="module")
def traverse():
    """1 deg across the fall line (uphill on the right) at 1.0 m/s, 20 s: with the heading hold that gets
    the rigid-body traverse's steer as its feed-forward and an integral (gaits.controllers_for), with the
    proportional hold alone, and with the hold off."""
    design = _on(1.0, 90.0)
    config = RunConfig(speed=1.0, duration=20.0)
    return (run(config, design), run(config, design, controllers=ControllerConfig(traverse_steer=False)),
            run(config, design, controllers=ControllerConfig(heading=HeadingHoldParams(gain=0.0))))


def test_across_the_fall_line_the_legs_steer_apart_and_hold_the_course(traverse):
    held, proportional, free = traverse
    assert not held.failed, held.failure
    assert len(held.steps) >= 2 * 55
    assert abs(_course_deg(held)) < 3.0                  # along the contour (measured: 0.6 deg)
    # the proportional hold alone turns downhill (measured 8.7-9.2 deg at three seeds)
    assert not proportional.failed, proportional.failure
    assert _course_deg(proportional) > 5.0
    # and without steering the traverse is unstable (docs/slopes.md: the stride's eigenvalue 1.06 at 1 deg)
    assert free.failed


def test_the_traverse_feedforward_steers_the_downhill_leg_wider():
    """gaits.controllers_for: the left (downhill) leg lands wider with the uphill on the right, the right
    one with it on the left; nothing along the fall line, on level ground, with the hold off or with
    traverse_steer False."""
    from lls_sim.mujoco_model.gaits import controllers_for
    gait = GaitTable.default().lookup(1.08)
    default = ControllerConfig()
    right = controllers_for(TerrainParams(math.radians(1.0), math.pi / 2), G, default, gait).heading
    left = controllers_for(TerrainParams(math.radians(1.0), -math.pi / 2), G, default, gait).heading
    assert 0.02 < right.feedforward < 0.05 and right.integral_gain > 0.0
    assert right.gain == default.heading.gain and right.limit == default.heading.limit
    assert left.feedforward == pytest.approx(-right.feedforward, rel=0.05)
    assert controllers_for(TerrainParams(math.radians(1.0), 0.0), G, default, gait) is default
    assert controllers_for(TerrainParams(0.0, math.pi / 2), G, default, gait) is default
    for kept in (ControllerConfig(heading=HeadingHoldParams(gain=0.0)), ControllerConfig(traverse_steer=False)):
        assert controllers_for(TerrainParams(math.radians(1.0), math.pi / 2), G, kept, gait) is kept


def test_a_resumed_climb_test_refuses_another_sweeps_rows(tmp_path):
    """The climb CSV is resumed by row: rows of a run up the fall line are not taken for a traverse."""
    from lls_sim.mujoco_model.climb import COLUMNS, climb_sweep
    from lls_sim.sweep.checkpoint import CsvCheckpoint
    row = {name: 0 for name in COLUMNS}
    row.update(incline_deg=1.0, heading_deg=0.0, speed=1.0, duration=60.0, seed=0, failure="", design="robot",
               grip_override="")
    CsvCheckpoint(tmp_path / "climb.csv", COLUMNS).add(0, [row[name] for name in COLUMNS])
    with pytest.raises(ValueError, match="holds another climb test's runs"):
        climb_sweep([1.0], 1.0, 60.0, tmp_path, heading=90.0)


def test_cli_refuses_an_incline_beyond_90_degrees():
    proc = subprocess.run([sys.executable, "-m", "lls_sim.cli.sim_run", "run", "--incline", "95"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert "--incline" in proc.stderr and "[-90, 90] deg" in proc.stderr


def test_cli_says_where_the_rigid_model_has_no_gait():
    proc = subprocess.run([sys.executable, "-m", "lls_sim.cli.sim_run", "run", "--incline", "8", "--duration", "1"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "no periodic gait" in lines[0] and "8.00 deg" in lines[0]


def _row(deg, failed=False, failure="", strides=180, t_end=60.0):
    from lls_sim.mujoco_model.climb import ClimbRow
    return ClimbRow(deg, 1.0, failed, failure, t_end, strides, 1.0, 0.0, 0.0, 1.08)


def test_climb_summary_names_the_steepest_climb_and_why_the_next_failed():
    from lls_sim.mujoco_model.climb import summary_lines
    rows = [_row(0.0), _row(1.0), _row(2.0), _row(3.0, True, "stalled", 40, 12.0), _row(4.0, True, "no gait: x", 0, 0.0)]
    assert summary_lines(rows) == ["steepest climb: 2 deg (180 strides without a fall)",
                                   "next, 3 deg: fell at 12.0 s: stalled"]
    # fewer strides than the bar is no climb, even without a fall
    assert summary_lines([_row(1.0, strides=59, t_end=20.0)]) == ["steepest climb: none",
                                                                   "next, 1 deg: 59 strides in 20 s, under 60"]
    assert summary_lines([_row(1.0), _row(2.0, True, "no gait: beyond the fold", 0)])[1] == \
        "next, 2 deg: no gait: beyond the fold"


def test_climb_command_writes_its_csv_figure_and_the_rows_without_a_gait(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lls_sim.cli.sim_run", "climb", "--inclines", "1", "8",
                           "--duration", "3", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "climb.png").stat().st_size > 10_000
    rows = (tmp_path / "climb.csv").read_text().strip().splitlines()
    assert len(rows) == 3
    lines = proc.stdout.splitlines()
    assert any(line.startswith("+1.0 deg at 1.00 m/s:") and "no fall" in line and "crank motor" in line
               and "against the claws' 14.7 N" in line for line in lines)
    assert any(line.startswith("+8.0 deg: no gait") for line in lines)
