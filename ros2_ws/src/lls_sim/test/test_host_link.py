"""Link supervision with a fake clock (lls_sim.bridge.link)."""
import pytest

from lls_sim.bridge.link import DISCONNECTED, DOWN, UP, LinkParams, LinkSupervisor


def run_frames(link, t0, t1, dt=0.001, seq0=0, skip=()):
    """Frames every dt from t0 to t1 (sequence numbers in ``skip`` are lost)."""
    seq, t = seq0, t0
    while t < t1 - 1e-12:
        if seq not in skip:
            link.on_frame(seq % 65536, t)
        seq += 1
        t += dt
    return seq


def test_up_while_frames_arrive_and_down_after_the_silence_timeout():
    link = LinkSupervisor(LinkParams(silence_timeout=0.05))
    assert link.state(0.0) == DISCONNECTED
    link.on_open(0.0)
    assert link.state(0.01) == DOWN              # open but nothing heard yet
    run_frames(link, 0.0, 1.0)
    last = 0.999
    assert link.state(last + 0.049) == UP
    assert link.state(last + 0.051) == DOWN
    assert link.downs == 1


def test_dropped_frames_from_sequence_gaps_across_the_wrap():
    link = LinkSupervisor()
    link.on_open(0.0)
    lost = {65534, 65535, 3, 100}
    run_frames(link, 0.0, 0.2, seq0=65530, skip={s for s in lost} | {s + 65536 for s in lost})
    assert link.dropped == 4
    assert link.frames == 200 - 4


def test_port_loss_then_reopen_counts_a_reconnect():
    link = LinkSupervisor(LinkParams(reopen_period=0.1))
    link.on_open(0.0)
    run_frames(link, 0.0, 0.5)
    link.on_close(0.5)
    assert link.state(0.5) == DISCONNECTED and link.downs == 1
    assert not link.should_try_open(0.55)
    assert link.should_try_open(0.61)
    link.on_open_failed(0.61)
    assert not link.should_try_open(0.65)
    assert link.should_try_open(0.72)
    link.on_open(0.72)
    assert link.reconnects == 1 and link.state(0.72) == DOWN
    run_frames(link, 0.73, 0.8, seq0=9)          # a rebooted board restarts its numbering
    assert link.state(0.8) == UP and link.dropped == 0


def test_frame_rate_per_period():
    link = LinkSupervisor()
    link.on_open(0.0)
    link.frame_rate(0.0)
    run_frames(link, 0.0, 1.0, skip={5, 6})
    assert link.frame_rate(1.0) == pytest.approx(998.0)


def test_params_are_validated():
    with pytest.raises(ValueError, match='silence_timeout'):
        LinkParams(silence_timeout=0.0)


def test_the_board_period_is_measured_and_lost_frames_do_not_lengthen_it():
    link = LinkSupervisor()
    link.on_open(0.0)
    run_frames(link, 0.0, 1.0, skip=set(range(0, 1000, 2)))     # every other frame lost
    assert link.period == pytest.approx(0.001, rel=1e-6) and link.dropped == 499


def test_silence_is_counted_in_board_periods_against_a_slowed_board():
    """50 ms at 1 kHz; 100 ms when the board's period is 2 ms of wall time (emulator at half speed)."""
    link = LinkSupervisor(LinkParams(silence_timeout=0.05))
    link.on_open(0.0)
    run_frames(link, 0.0, 2.0, dt=0.002)
    last = 1.998
    assert link.period == pytest.approx(0.002, rel=1e-6)
    assert link.state(last + 0.09) == UP and link.state(last + 0.11) == DOWN
