"""Robot design parameters: defaults are the paper's, bad values are rejected by name, YAML round-trips."""
import math

import pytest

from lls_sim.mujoco_model.robot_params import RobotDesign, load_design


def test_defaults_are_the_papers_values():
    d = RobotDesign()
    assert d.total_mass == pytest.approx(1.5)          # IV-A: 1.5 kg
    assert d.body.yaw_inertia == 0.00894                 # IV-A
    assert d.leg.rest_length == 0.14 and d.leg.crank_length == 0.015
    assert d.leg.stiffness == 315.0 and d.leg.damping == 1.0
    assert d.hip_position("left") == (-0.04, 0.06) and d.hip_position("right") == (-0.04, -0.06)
    assert (d.body.envelope_lateral, d.body.envelope_fore_aft, d.body.envelope_height) == (0.40, 0.15, 0.20)


@pytest.mark.parametrize("section, change, name", [
    ("body", {"mass": -1.0}, "body.mass"),
    ("leg", {"piston_mass": -0.001}, "leg.piston_mass"),
    ("leg", {"crank_length": 0.06}, "leg.crank_length"),     # a crank longer than its rod (0.05 m)
    ("hips", {"lateral": 0.25}, "hips.lateral"),             # COP outside the 40 cm width
    ("hips", {"fore_aft": -0.09}, "hips.fore_aft"),          # COP outside the 15 cm length
    ("casters", {"friction_coefficient": -0.1}, "casters.friction_coefficient"),
    ("leg", {"damper_on": "spring"}, "leg.damper_on"),
    ("numerics", {"control_dt": 0.0007}, "numerics.control_dt"),
])
def test_bad_parameters_are_rejected_with_their_name(section, change, name):
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        RobotDesign().replace(**{section: change})


def test_nan_is_rejected():
    with pytest.raises(ValueError, match="leg.stiffness"):
        RobotDesign().replace(leg={"stiffness": math.nan})


def test_yaml_round_trip(tmp_path):
    d = RobotDesign().replace(casters={"friction_coefficient": 0.004}, leg={"damping": 0.5})
    d.to_yaml(tmp_path / "robot.yaml")
    assert RobotDesign.from_yaml(tmp_path / "robot.yaml") == d


def test_yaml_unknown_key_is_rejected(tmp_path):
    (tmp_path / "r.yaml").write_text("robot:\n  leg:\n    stifness: 300\n")
    with pytest.raises(ValueError, match="stifness"):
        RobotDesign.from_yaml(tmp_path / "r.yaml")


def test_shipped_robot_yaml_is_the_default_design():
    assert load_design() == RobotDesign()


def test_rigid_body_model_reads_the_same_values():
    d = RobotDesign().replace(leg={"stiffness": 300.0, "damping": 0.7}, hips={"lateral": 0.05, "fore_aft": -0.03})
    p = d.to_lls_params()
    assert (p.m, p.I, p.k, p.c, p.l0, p.l_dev, p.d1, p.d2) == pytest.approx(
        (d.total_mass, d.body.yaw_inertia, 300.0, 0.7, 0.14, 0.015, 0.05, -0.03))
