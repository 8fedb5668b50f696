"""SampleSchedule: which observer samples a stepped backend takes (lls_sim.bridge.sample_schedule)."""
import pytest

from lls_sim.bridge.sample_schedule import ClockTicks, SampleSchedule


@pytest.mark.parametrize('every', [(1,), (4,), (4, 10), (3, 7, 10), ()])
def test_next_wanted_is_the_first_sample_a_stream_divides(every):
    schedule = SampleSchedule(every)
    for k in range(0, 200):
        brute = next((j for j in range(k, k + 200) if any(j % n == 0 for n in every)), None)
        assert schedule.next_wanted(k) == brute
        assert schedule.wanted(k) == any(k % n == 0 for n in every)


def test_the_streams_that_run_make_the_schedule():
    assert SampleSchedule.of_streams(None, 10, 4) == SampleSchedule((4, 10))
    assert SampleSchedule.of_streams(1, 10, 4) == SampleSchedule((1,))     # every sample: nothing else matters
    assert SampleSchedule.of_streams(None, None, None) == SampleSchedule(())
    assert SampleSchedule.of_streams(4, None, 4) == SampleSchedule((4,))


@pytest.mark.parametrize('bad', [(0,), (-2,), (2.5,)])
def test_a_stream_every_zero_negative_or_fractional_samples_is_refused(bad):
    with pytest.raises(ValueError, match='SampleSchedule.every'):
        SampleSchedule(bad)


PERIOD = 0.005      # the bridge's 200 Hz sample grid [s]


def due_times(ticks, indices):
    return [k for k in indices if ticks.due(k * PERIOD)]


def test_clock_is_due_on_every_decimation_th_tick_of_the_sample_grid():
    assert due_times(ClockTicks(PERIOD, 10), range(0, 95)) == list(range(0, 95, 10))
    assert due_times(ClockTicks(PERIOD, 1), range(3, 9)) == list(range(3, 9))


def test_a_backend_that_skips_samples_gets_the_same_clock_ticks():
    # The ground truth wants every 4th sample, /clock every 10th: the backend took only those.
    taken = [k for k in range(0, 200) if k % 4 == 0 or k % 10 == 0]
    assert due_times(ClockTicks(PERIOD, 10), taken) == list(range(0, 200, 10))


def test_a_skipped_tick_makes_the_next_sample_due_and_the_grid_goes_on():
    # Samples 15..30 never came (a stalled backend): ticks 20 and 30 are missed, /clock goes out
    # with the next sample, 31, and then on the grid again.
    taken = [k for k in range(0, 60) if not 15 <= k < 31]
    assert due_times(ClockTicks(PERIOD, 10), taken) == [0, 10, 31, 40, 50]


def test_times_off_the_grid_by_rounding_find_their_tick():
    ticks = ClockTicks(PERIOD, 10)
    assert [ticks.due(k * PERIOD + e) for k, e in ((0, 1e-12), (9, -1e-12), (10, -1e-12), (11, 1e-12))] == \
        [True, False, True, False]


@pytest.mark.parametrize('period, decimation', [(0.0, 10), (PERIOD, 0), (PERIOD, 2.5)])
def test_clock_ticks_refuse_a_grid_of_no_period_or_a_bad_decimation(period, decimation):
    with pytest.raises(ValueError, match='ClockTicks'):
        ClockTicks(period, decimation)
