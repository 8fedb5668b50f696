"""The run summary's cut at the run's duration."""
import pytest

from lls_sim.run_summary import cut_at_duration


def test_a_run_past_its_duration_is_cut_there_at_its_measured_real_time_factor():
    """10.25 s of robot time in 1.025 s of wall time (10x): the 10 s run took 1.0 s."""
    robot, wall = cut_at_duration(10.25, 1.025, 10.0)
    assert robot == 10.0
    assert wall == pytest.approx(1.0, rel=1e-12)
    assert robot / wall == pytest.approx(10.25 / 1.025, rel=1e-12)


def test_a_run_that_ended_before_its_duration_is_left_as_it_is():
    assert cut_at_duration(4.0, 0.5, 10.0) == (4.0, 0.5)
    assert cut_at_duration(10.0, 2.0, 10.0) == (10.0, 2.0)
    assert cut_at_duration(0.0, 0.0, 10.0) == (0.0, 0.0)
