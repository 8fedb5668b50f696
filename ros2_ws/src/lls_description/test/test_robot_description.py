"""The robot's description: the packaged design file, its variants, and the leg geometry read from it.

Expected values are the paper's (Section II-B/C, IV-A: l0 = 0.14 m, l_dev = 0.015 m, hips at
+-0.06 m lateral, 0.04 m behind) and the climbing design of docs/slopes.md (30 mm crank, 100 mm rod).
"""
import pytest

from lls_description.leg_geometry import LegGeometry
from lls_description.robot_file import ROBOT_FILE, robot_sections


def test_the_packaged_robot_has_the_papers_leg_and_hips():
    g = LegGeometry.of_robot()
    assert (g.rest_length, g.crank_length, g.hip_lateral, g.hip_fore_aft) == (0.14, 0.015, 0.06, -0.04)
    assert g == LegGeometry.of_robot(str(ROBOT_FILE)) == LegGeometry.of_robot('')


def test_the_climbing_variant_changes_the_crank_and_the_rod_only():
    level, climbing = LegGeometry.of_robot(), LegGeometry.of_robot(variant='climbing')
    assert (climbing.crank_length, climbing.rod_length) == (0.03, 0.1)
    assert (climbing.rest_length, climbing.hip_lateral, climbing.hip_fore_aft) == (
        level.rest_length, level.hip_lateral, level.hip_fore_aft)
    assert robot_sections(variant='climbing')['leg']['stiffness'] == robot_sections()['leg']['stiffness']


def test_an_unknown_variant_is_refused_by_name():
    with pytest.raises(ValueError, match=r"no variant 'stilts' \(it has: climbing\)"):
        robot_sections(variant='stilts')


def test_another_design_file_is_read_each_time(tmp_path):
    path = tmp_path / 'robot.yaml'
    path.write_text('robot:\n  leg: {rest_length: 0.2, crank_length: 0.02, rod_length: 0.06}\n'
                    '  hips: {lateral: 0.07, fore_aft: 0.0}\n')
    assert LegGeometry.of_robot(str(path)) == LegGeometry(0.2, 0.02, 0.06, 0.0, 0.07)
    path.write_text(path.read_text().replace('0.2,', '0.25,'))
    assert LegGeometry.of_robot(str(path)).rest_length == 0.25


def test_sections_are_copies_the_caller_may_change():
    robot_sections()['leg']['rest_length'] = 1.0
    assert LegGeometry.of_robot().rest_length == 0.14


@pytest.mark.parametrize('crank, rod, rest', [(0.0, 0.05, 0.14), (0.06, 0.05, 0.14), (0.015, 0.2, 0.14)])
def test_a_crank_slider_that_cannot_be_built_is_refused(crank, rod, rest):
    with pytest.raises(ValueError, match='0 < crank_length'):
        LegGeometry(rest, crank, rod, -0.04, 0.06)
