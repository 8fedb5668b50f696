"""The contact switch filter's parameter (the debounce itself is the board's:
ros2_ws/src/lls_board/test/test_contact_debounce.py)."""
import pytest

from lls_control.contact_events import DebounceParams


@pytest.mark.parametrize("samples", [0, -1, 1.5, 2.0])
def test_debounce_must_be_an_integer_of_at_least_one_sample(samples):
    with pytest.raises(ValueError, match="samples"):
        DebounceParams(samples=samples)


def test_one_sample_is_no_debounce_and_two_is_the_default():
    assert DebounceParams(samples=1).samples == 1
    assert DebounceParams().samples == 2
