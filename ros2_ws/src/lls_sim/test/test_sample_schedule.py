"""SampleSchedule: which observer samples a stepped backend takes (lls_sim.bridge.sample_schedule)."""
import pytest

from lls_sim.bridge.sample_schedule import SampleSchedule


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
