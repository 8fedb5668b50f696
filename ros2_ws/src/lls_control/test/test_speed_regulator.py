"""The stride-level speed loop against plants whose answer is known."""
import math

import pytest

from lls_control.speed_regulator import CommandOutcome, SpeedLoopParams, SpeedRegulator

NONE = ((1.0, 1.0),)          # no feed-forward: the loop alone


def run_plant(reg, stances, ratio, lag=0.0, start=0):
    """A robot that runs table_speed / ratio, reached as a first-order lag per stance."""
    speed = None
    for n in range(start, start + stances):
        table = reg.table_speed()
        reg.planned(n, table)
        target = table / ratio(n) if callable(ratio) else table / ratio
        speed = target if speed is None else lag * speed + (1 - lag) * target
        reg.on_stance(n, speed)
    return speed


def test_the_loop_learns_a_constant_ratio_and_runs_at_the_command():
    reg = SpeedRegulator(1.0, SpeedLoopParams(feedforward=NONE))
    speed = run_plant(reg, 400, 1.08, lag=0.5)
    assert reg.scale == pytest.approx(1.08, rel=1e-6)
    assert speed == pytest.approx(1.0, rel=1e-6)


def test_a_speed_step_is_followed_at_once_through_the_table():
    """With the ratio learnt, a step of the command changes the table speed in the same stance."""
    reg = SpeedRegulator(1.0, SpeedLoopParams(feedforward=NONE))
    run_plant(reg, 400, 1.08)
    assert reg.command(1.3) == CommandOutcome.ACCEPTED
    assert reg.table_speed() == pytest.approx(1.3 * 1.08, rel=1e-6)


def test_without_the_loop_the_ratio_stays_one():
    reg = SpeedRegulator(1.0, SpeedLoopParams(ki=0.0, feedforward=NONE))
    assert run_plant(reg, 50, 1.08) == pytest.approx(1.0 / 1.08)
    assert reg.scale == 1.0


def test_the_scale_is_bounded():
    reg = SpeedRegulator(1.0, SpeedLoopParams(max_scale_error=0.2, feedforward=NONE))
    run_plant(reg, 500, 3.0)
    assert reg.scale == pytest.approx(1.2)


def test_clamped_and_rejected_commands():
    reg = SpeedRegulator(1.0, SpeedLoopParams(low=0.6, high=1.4))
    assert reg.command(2.0) == CommandOutcome.CLAMPED and reg.commanded == 1.4
    assert reg.command(0.1) == CommandOutcome.CLAMPED and reg.commanded == 0.6
    assert reg.command(1.1) == CommandOutcome.ACCEPTED and reg.commanded == 1.1
    for bad in (math.nan, math.inf, -math.inf):
        assert reg.command(bad) == CommandOutcome.REJECTED
    assert reg.commanded == 1.1 and reg.rejected == 3


def test_a_stance_without_estimate_teaches_nothing():
    reg = SpeedRegulator(1.0, SpeedLoopParams(feedforward=NONE, settle_stances=0))
    reg.planned(0, 1.0)
    reg.planned(1, 1.0)
    reg.on_stance(0, 0.9)
    reg.on_stance(1, None)          # a missed switch: the stride average starts again
    reg.planned(2, 1.0)
    reg.on_stance(2, 0.9)
    assert reg.scale == 1.0
    reg.planned(3, 1.0)
    reg.on_stance(3, 0.9)
    assert reg.scale > 1.0


def test_the_first_stances_teach_nothing_and_the_start_is_the_feedforward():
    reg = SpeedRegulator(1.0, SpeedLoopParams(feedforward=((1.0, 1.1),), settle_stances=8))
    assert reg.table_speed() == pytest.approx(1.1)
    run_plant(reg, 8, 2.0)                     # a robot far off: its first 8 stances are not listened to
    assert reg.scale == 1.1
    run_plant(reg, 2, 2.0, start=8)
    assert reg.scale > 1.1


def test_the_feedforward_follows_the_command_and_the_loop_learns_only_the_rest():
    """A robot whose ratio is the feed-forward's times 1.02 at every speed: after a step of the command
    the table speed is at once the new command times its feed-forward ratio times the learnt 1.02."""
    ff = ((0.6, 1.2), (1.0, 1.1), (1.4, 1.05))
    params = SpeedLoopParams(feedforward=ff, low=0.6, high=1.4)
    assert params.feedforward_ratio(0.8) == pytest.approx(1.15)
    assert params.feedforward_ratio(0.3) == 1.2 and params.feedforward_ratio(2.0) == 1.05
    reg = SpeedRegulator(0.8, params)
    speed = run_plant(reg, 400, lambda n: params.feedforward_ratio(reg.commanded) * 1.02)
    assert speed == pytest.approx(0.8, rel=1e-6) and reg.correction == pytest.approx(1.02, rel=1e-6)
    reg.command(1.2)
    assert reg.table_speed() == pytest.approx(1.2 * 1.075 * 1.02, rel=1e-6)


@pytest.mark.parametrize("bad", [dict(low=0.0), dict(low=1.5, high=1.4), dict(ki=1.5), dict(ki=math.nan),
                                 dict(max_scale_error=1.0), dict(feedforward=((1.0, 3.0),)), dict(feedforward=((1.0, 1.1), (0.9, 1.1))), dict(settle_stances=-1)])
def test_bad_parameters_are_refused_by_name(bad):
    with pytest.raises(ValueError, match="SpeedLoopParams"):
        SpeedLoopParams(**bad)
