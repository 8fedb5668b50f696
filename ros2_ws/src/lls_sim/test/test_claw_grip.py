"""The claws' grip on the MuJoCo robot (paper V-C, Fig. 12): the foot pin's force against the grip limit."""
import math

import numpy as np
import pytest

from lls_sim.mujoco_model.robot_params import ClawParams, RobotDesign
from lls_sim.mujoco_model.runner import RunConfig, run


def _closed_loop(design, seconds):
    """A closed loop at 1.0 m/s stepped by hand, so that the pin can be read after each period."""
    from lls_sim.mujoco_model.sim_loop import SimLoop
    from lls_control.controller_config import ControllerConfig
    from lls_sim.mujoco_model.gaits import gait_for_speed
    from lls_sim.mujoco_model.robot_sim import RobotSim

    sim = RobotSim(design)
    config = ControllerConfig()
    gait, _ = gait_for_speed(config.speed_loop.feedforward_ratio(1.0))
    loop = SimLoop(sim, gait, config, commanded=1.0)
    for _ in range(int(round(seconds / 0.001))):
        loop.tick()
        yield sim


def test_the_pin_holds_the_leg_force_along_the_leg():
    """MuJoCo's constraint force on the planted foot against the leg's own force (spring + damper from the
    piston) and the hip-to-foot line: the 10 g leg and the hip's swing torque are all that differ."""
    pin_force, leg_force, off_axis = [], [], []
    for sim in _closed_loop(RobotDesign(), 2.0):
        side = sim.stance_switch.stance
        fx, fy = sim.pin_force(side)
        f = sim._leg_forces()[side]
        if sim.time < 0.3 or f < 1.0:
            continue
        hip = sim.data.xpos[sim._leg_body[side], :2]
        foot = sim.data.xpos[sim._foot_body[side], :2]
        axis = (hip - foot) / np.linalg.norm(hip - foot)
        pin_force.append(math.hypot(fx, fy))
        leg_force.append(f)
        off_axis.append(abs(axis[0] * fy - axis[1] * fx) / math.hypot(fx, fy))
    pin_force, leg_force = np.array(pin_force), np.array(leg_force)
    assert len(pin_force) > 1000
    assert np.median(np.abs(pin_force - leg_force)) < 0.05
    assert np.percentile(np.abs(pin_force - leg_force), 95) < 0.03 * leg_force.max()   # touch-down's jolt aside
    assert np.median(off_axis) < 0.02


def test_a_grip_below_the_gaits_demand_lets_the_foot_slip():
    """At 1.0 m/s the leg force peaks near 6.3 N: claws that hold 4 N let go in the first stance that
    loads its leg past 4 N, and the run ends there, saying so."""
    design = RobotDesign().replace(claws={"grip_force": 4.0})
    result = run(RunConfig(speed=1.0, duration=3.0), design)
    assert result.failed
    assert result.failure.startswith("grip lost: the ") and "> the claws' 4.00 N" in result.failure
    log = result.log
    loaded = np.maximum(log["f_left"], log["f_right"]) > 4.0
    first = float(log["t"][np.argmax(loaded)])
    slip = float(result.failure.split(" slipped at ")[1].split(" s")[0])
    assert slip == pytest.approx(first, abs=0.005)
    assert result.grip_peak > 4.0


def test_the_default_grip_holds_the_speed_range_and_reports_its_peak():
    """The robot's weight as grip (14.7 N) holds the fastest gait, whose peak foot force is the leg's."""
    result = run(RunConfig(speed=1.4, duration=5.0), RobotDesign())
    assert not result.failed, result.failure
    peak_leg = float(np.max(np.maximum(result.log["f_left"], result.log["f_right"])))
    assert result.grip_peak == pytest.approx(peak_leg, rel=0.05)
    assert result.grip_peak < ClawParams().grip_force


@pytest.mark.parametrize("grip", [0.0, -1.0, float("nan"), "strong"])
def test_a_bad_grip_is_refused_with_its_name_and_range(grip):
    with pytest.raises(ValueError, match=r"claws\.grip_force .* must be a number > 0 \[N\]"):
        RobotDesign().replace(claws={"grip_force": grip})


def test_an_unbreakable_pin_round_trips_through_yaml(tmp_path):
    design = RobotDesign().replace(claws={"grip_force": math.inf})
    design.to_yaml(tmp_path / "robot.yaml")
    assert RobotDesign.from_yaml(tmp_path / "robot.yaml").claws.grip_force == math.inf


def _backend_health(grip, periods=300):
    from lls_sim.mujoco_model.mujoco_backend import MujocoBackend
    from lls_sim.mujoco_model.robot_sim import RobotSim

    backend = MujocoBackend(speed=1.0, sim=RobotSim(RobotDesign().replace(claws={"grip_force": grip})))
    backend.arm()
    for _ in range(periods):
        backend.begin_period()
        backend.end_period()
    return backend.health()["foot_grip"]


def test_the_sim_bridge_says_on_diagnostics_when_a_foot_slipped():
    """The bridge's /diagnostics carry the claws' state: the first stance loads its leg past 2 N."""
    assert _backend_health(2.0).startswith("grip lost: the left foot slipped at ")
    held = _backend_health(ClawParams().grip_force)
    assert held.startswith("held: peak ") and held.endswith(" of 14.70 N")
    assert 2.0 < float(held.split()[2]) < 14.7
