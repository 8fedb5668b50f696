"""Debounced touch-down / lift-off events."""
import pytest

from lls_control.contact_events import ContactEventDetector, DebounceParams, EventKind

DT = 0.001


def feed(det, samples):
    """samples: list of (left, right, left_hip, right_hip); returns all events."""
    out = []
    for k, (l, r, ql, qr) in enumerate(samples):
        out += det.update(k * DT, {"left": l, "right": r}, {"left": ql, "right": qr})
    return out


def test_swap_gives_liftoff_then_touchdown_stamped_at_the_first_sample():
    det = ContactEventDetector({"left": True, "right": False}, DebounceParams(samples=3))
    samples = [(True, False, 1.0, -2.0)] * 5 + [(False, True, 2.1 + 0.01 * k, -1.04 - 0.01 * k) for k in range(5)]
    ev = feed(det, samples)
    assert [(e.kind, e.side) for e in ev] == [(EventKind.LIFTOFF, "left"), (EventKind.TOUCHDOWN, "right")]
    # Reported at the 3rd agreeing sample, stamped with the 1st one's time and hip angle.
    assert all(e.time == pytest.approx(5 * DT) for e in ev)
    assert ev[0].hip_angle == pytest.approx(2.1) and ev[1].hip_angle == pytest.approx(-1.04)
    assert ev[0].step_index == 0 and ev[1].step_index == 1


def test_bounces_shorter_than_the_debounce_are_ignored():
    det = ContactEventDetector({"left": True, "right": False}, DebounceParams(samples=3))
    samples = [(True, False, 1.0, -2.0)] * 3 + [(False, False, 1.0, -2.0)] * 2 + [(True, False, 1.0, -2.0)] * 5
    assert feed(det, samples) == []
    assert det.contact("left")


def test_step_index_counts_touchdowns():
    det = ContactEventDetector({"left": True, "right": False}, DebounceParams(samples=1))
    pattern = []
    for stride in range(3):
        pattern += [(True, False, 1.0, -2.0)] * 4 + [(False, True, 2.0, -1.0)] * 4
    ev = feed(det, pattern)
    tds = [e for e in ev if e.kind == EventKind.TOUCHDOWN]
    assert [e.step_index for e in tds] == list(range(1, len(tds) + 1))
    los = [e for e in ev if e.kind == EventKind.LIFTOFF]
    assert [e.step_index for e in los] == list(range(0, len(los)))


def test_debounce_must_be_at_least_one_sample():
    with pytest.raises(ValueError, match="samples"):
        DebounceParams(samples=0)
