"""The plant's period in C (plant.c) and the closed loop that runs it (closed_loop.c)."""
import ctypes
import math
import random

import pytest

from lls_plant import plant_library as pl


def test_hypot2_is_cpythons_math_hypot_to_the_bit():
    """The plant's speed and claw force use CPython's math.hypot algorithm (not libm's hypot), so that they
    are the Python model's numbers: the reference here is CPython itself."""
    hypot2 = pl.load().lls_hypot2
    rnd = random.Random(7)
    for i in range(50_000):
        x = rnd.uniform(-1.0, 1.0) * 10.0 ** rnd.uniform(-20, 20)
        y = x * rnd.uniform(0.5, 2.0) if i % 2 else rnd.uniform(-1.0, 1.0) * 10.0 ** rnd.uniform(-20, 20)
        assert hypot2(x, y) == math.hypot(x, y), (x, y)
    for x, y in ((3.0, 4.0), (0.0, -0.0), (5e-324, 1e-323), (1e308, 1e308), (-2.5, 0.0)):
        assert hypot2(x, y) == math.hypot(x, y), (x, y)
    assert hypot2(3.0, 4.0) == 5.0
    assert hypot2(math.inf, math.nan) == math.inf and math.isnan(hypot2(1.0, math.nan))


def _events(loop):
    return [(e.kind, e.side, e.time, e.hip_angle, e.step_index, e.crank_angle, e.yaw) for e in loop.events]


def _period_by_period_backend():
    """The MuJoCo backend with every period begun and ended from Python (SteppedBackend's own
    run_periods, not lls_loop_run)."""
    from lls_sim.bridge.backend import SteppedBackend
    from lls_sim.mujoco_model.mujoco_backend import MujocoBackend

    class PeriodByPeriod(MujocoBackend):
        run_periods = SteppedBackend.run_periods

    return PeriodByPeriod


def test_the_loop_in_c_runs_the_periods_the_period_by_period_loop_runs(monkeypatch):
    """SimLoop over the backend whose periods run in C (lls_loop_run, stopping where the host is needed)
    and over one stepped period by period from Python give the same events and the same final state to
    the bit."""
    from lls_sim.mujoco_model import sim_loop
    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.gaits import gait_for_speed

    gait, _ = gait_for_speed(1.0)
    n = 3000
    fast = sim_loop.SimLoop(RobotSim(seed=3), gait)
    fast.run_until(n)
    monkeypatch.setattr(sim_loop, "MujocoBackend", _period_by_period_backend())
    slow = sim_loop.SimLoop(RobotSim(seed=3), gait)
    for _ in range(n):
        slow.tick()
    assert type(slow.backend).__name__ == "PeriodByPeriod"
    assert fast.period == slow.period == n
    assert len(_events(slow)) >= 30                  # about 18 stances in 3 s, two events each
    assert _events(fast) == _events(slow)
    assert fast.sim.data.qpos.tolist() == slow.sim.data.qpos.tolist()
    assert fast.sim.data.qvel.tolist() == slow.sim.data.qvel.tolist()
    assert [t.time for t in fast.sim.transitions] == [t.time for t in slow.sim.transitions]


def test_advance_stops_before_a_period_at_the_stop_time_and_at_its_checks():
    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.sim_loop import CHECK, EVENTS, STOP, SimLoop
    from lls_sim.mujoco_model.gaits import gait_for_speed

    gait, _ = gait_for_speed(1.0)
    loop = SimLoop(RobotSim(), gait)
    while loop.advance(10_000, stop_time=0.0405) != STOP:   # events on the way: answered, on again
        pass
    assert loop.period == 41 and loop.sim.time == pytest.approx(0.041)     # the first period at t >= 0.0405
    status = loop.advance(10_000, check_every=7, check_phase=3)
    while status == EVENTS:
        status = loop.advance(10_000, check_every=7, check_phase=3)
    assert status == CHECK and loop.period % 7 == 3
    assert loop.advance(loop.period + 2) == STOP and loop.period % 7 == 5


def test_a_binding_that_disagrees_with_the_library_is_refused(monkeypatch):
    """The mirrors' sizes are checked at load: a mirror with a field more fails with its name."""
    class Wrong(ctypes.Structure):
        _fields_ = pl.StanceTransitionC._fields_ + [("extra", ctypes.c_double)]

    monkeypatch.setattr(pl, "MIRRORS", ((2, Wrong),))
    pl.load.cache_clear()
    try:
        with pytest.raises(ImportError, match="Wrong is .* bytes here"):
            pl.load()
    finally:
        monkeypatch.undo()
        pl.load.cache_clear()
