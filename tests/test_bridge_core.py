"""The bridge's pure core: arming, plan hand-over in lockstep, real-time pacing, safe stops (no ROS)."""
import pytest

from lls_control.contact_events import EventKind, LegEvent
from lls_control.controller_config import ControllerConfig
from lls_control.gait_controller import GaitController
from lls_control.gait_planner import GaitPlanner
from lls_control.leg_plans import StancePlan, SwingPlan
from lls_sim.bridge.backend import Backend, BackendError, BackendUpdate, SteppedBackend
from lls_control.gait_table import GaitTable
from lls_sim.bridge.bridge_core import BridgeCore, BridgeParams
from lls_sim.bridge.realtime_pacer import RealtimePacer
from lls_sim.mujoco_model.mujoco_backend import MujocoBackend
from lls_sim.mujoco_model.sim_loop import SimLoop
from lls_sim.mujoco_model.robot_sim import RobotSim


class CountingBoard(Backend):
    """A board that only counts plans and keepalives; it runs its periods itself (no stepping calls)."""

    def __init__(self):
        self.now = 0.0
        self.plans, self.keepalives, self.periods = [], 0, 0
        self._armed = False
        self.link = True
        self.events_at = {}          # period index -> events begin_period returns

    @property
    def time(self):
        return self.now

    def load_plan(self, plan):
        self.plans.append(plan)

    def poll(self):
        return BackendUpdate()

    def latest(self):
        return None

    def arm(self):
        self._armed = True

    def disarm(self):
        self._armed = False

    @property
    def armed(self):
        return self._armed

    def keepalive(self):
        self.keepalives += 1

    @property
    def link_up(self):
        return self.link



class FakeBackend(CountingBoard, SteppedBackend):
    """The counting board as a simulation the host steps: periods counted, its clock set by the test."""

    def begin_period(self):
        return self.events_at.get(self.periods, ())

    def end_period(self):
        self.periods += 1
        self.now += 0.001


def initial(core):
    for side, hip in (('left', 1.0), ('right', -1.0)):
        core.on_plan(StancePlan(side, 0, 20.0))
        core.on_plan(SwingPlan(side, 0, hip))


def test_lockstep_needs_a_backend_the_host_steps_and_real_time_takes_any():
    board = CountingBoard()
    assert not hasattr(board, 'begin_period')           # the board's interface has no stepping calls
    with pytest.raises(BackendError, match='lockstep needs a backend the host steps'):
        BridgeCore(board, BridgeParams(lockstep=True))
    assert BridgeCore(board, BridgeParams(lockstep=False)).backend is board
    assert BridgeCore(FakeBackend(), BridgeParams(lockstep=True)).backend.simulated


def test_arming_waits_for_both_legs_plans_from_both_sources_and_names_the_missing_one():
    core = BridgeCore(FakeBackend(), BridgeParams(lockstep=True))
    core.on_plan(StancePlan('left', 0, 20.0))
    core.on_plan(StancePlan('right', 0, 20.0))
    core.on_plan(SwingPlan('left', 0, 1.0))
    with pytest.raises(BackendError, match='swing_controller'):
        core.arm(0.0)
    assert not core.backend.armed
    core.on_plan(SwingPlan('right', 0, -1.0))
    core.arm(0.0)
    assert core.backend.armed and core.state == 'armed'


def test_lockstep_stops_after_an_event_hands_its_plans_over_a_fixed_delay_later_and_waits_there():
    backend = FakeBackend()
    backend.events_at[5] = (LegEvent(EventKind.TOUCHDOWN, 'right', 0.005, -1.0, 1),)
    logs = []
    core = BridgeCore(backend, BridgeParams(lockstep=True, lockstep_timeout=2.0, plan_delay=20),
                      log=lambda level, text: logs.append((level, text)))
    initial(core)
    core.arm(0.0)
    assert core.step_lockstep(0.0, max_periods=10) == 6           # stops after the event's period 5:
    assert backend.periods == 6 and core.waiting is None           # the caller publishes it at once
    assert core.step_lockstep(0.0, max_periods=4) == 4             # the event's plans are not due yet
    stance = StancePlan('left', 2, 20.0)
    core.on_plan(stance)
    assert stance not in backend.plans                             # held until its period
    assert core.step_lockstep(0.0, max_periods=100) == 15         # stopped inside period 25 = 5 + 20
    assert core.waiting == {('swing_controller', 'left', 2)}
    assert backend.plans[-1] == stance and backend.periods == 25  # handed over in that period
    assert core.step_lockstep(1.0) == 0                           # still waiting: nothing moves
    assert core.step_lockstep(2.5) == 0
    assert any('late node(s) swing_controller' in text for _, text in logs)   # named after 2 s
    core.on_plan(SwingPlan('left', 2, 1.0))
    assert core.step_lockstep(2.6, max_periods=10) == 10
    assert backend.periods == 35


def test_the_real_time_pacer_steps_the_periods_due_and_counts_late_and_skipped_ones():
    pacer = RealtimePacer(period=0.001, max_catch_up=20)
    pacer.restart(100.0)
    assert pacer.due(100.0005) == 0
    assert pacer.due(100.0012) == 1 and pacer.late == 0
    assert pacer.next_wake() == pytest.approx(100.002)
    assert pacer.due(100.0043) == 3 and pacer.late == 2      # woke 2 periods late
    assert pacer.due(100.1) == 20                             # a stall: catch up 20 at most
    assert pacer.skipped == 100 - 4 - 20 and pacer.stepped == 24


def test_the_simulated_board_runs_in_real_time_in_its_own_process_and_ends_with_the_bridge():
    """Plans in, events out across the process boundary; the child's clock follows the wall clock."""
    import time
    from lls_sim.mujoco_model.simulated_board import SimulatedBoardBackend
    backend = SimulatedBoardBackend()
    try:
        core = BridgeCore(backend, BridgeParams(lockstep=False))
        host = GaitController(GaitPlanner(GaitTable.default().lookup(1.0)))
        for stance, swing in host.initial_plans().values():
            core.on_plan(stance)
            core.on_plan(swing)
        core.arm(time.monotonic())
        events = []
        deadline = time.monotonic() + 30.0
        while backend.time < 1.0 and time.monotonic() < deadline:
            time.sleep(0.005)
            for e in backend.poll().events:
                events.append(e)
                for plan in host.on_event(e):
                    core.on_plan(plan)
        assert backend.time >= 1.0
        steps = [e.step_index for e in events if e.kind == EventKind.TOUCHDOWN]
        assert len(steps) >= 5 and steps == list(range(1, len(steps) + 1))
        health = backend.health()
        assert int(health['periods']) >= 1000 and health['stance_plans_late'] == '0'
    finally:
        backend.close()
    assert not backend.link_up and backend.fault


def test_a_silent_source_in_real_time_is_a_safe_stop_naming_it_and_the_watchdog_stays_fed():
    backend = FakeBackend()
    logs = []
    core = BridgeCore(backend, BridgeParams(lockstep=False, source_timeout=0.5),
                      log=lambda level, text: logs.append((level, text)))
    initial(core)
    core.arm(0.0)
    for k in range(40):                     # 0.4 s: swing plans keep coming, stance plans stop
        backend.now += 0.01
        core.on_plan(SwingPlan('left', 0, 1.0))
        core.supervise(backend.now)
    assert core.state == 'armed'
    fed = backend.keepalives
    for k in range(20):
        backend.now += 0.01
        core.on_plan(SwingPlan('left', 0, 1.0))
        core.supervise(backend.now)
    assert core.state == 'safe_stop' and not backend.armed
    assert 'crank_controller' in core.stop_reason and 'swing_controller' not in core.stop_reason
    assert backend.keepalives == fed + 20   # the bridge is alive: the board's watchdog is fed


def test_a_lost_link_is_a_safe_stop():
    backend = FakeBackend()
    core = BridgeCore(backend, BridgeParams(lockstep=False))
    initial(core)
    core.arm(0.0)
    backend.link = False
    core.supervise(0.01)
    assert core.state == 'safe_stop' and 'link' in core.stop_reason and not backend.armed


def test_lockstep_bridge_and_standalone_loop_give_the_same_gait_events():
    """The bridge core over the MuJoCo backend as the bridge node drives it (sampled at 200 Hz, chunks of
    periods, a poll after each), plans from GaitController: the standalone loop's events (SimLoop, the
    same wiring with no samples, stepped period by period)."""
    backend = MujocoBackend(1.0, seed=0)
    loop = SimLoop(RobotSim(seed=0), backend.gait)          # the same gait, the same controllers
    while loop.sim.time < 3.0:
        loop.tick()
    core = BridgeCore(backend, BridgeParams(lockstep=True))
    host = ControllerConfig().gait_controller(backend.gait)
    for stance, swing in host.initial_plans().values():
        core.on_plan(stance)
        core.on_plan(swing)
    core.arm(0.0)
    events = []
    while backend.time < 3.0:
        core.step_lockstep(0.0, max_periods=1000)
        for e in backend.poll().events:
            events.append(e)
            for plan in host.on_event(e):
                core.on_plan(plan)
    standalone = [e for e in loop.events if e.time < 2.9]
    events = [e for e in events if e.time < 2.9]
    assert len(events) == len(standalone) > 30
    assert [(e.kind, e.side, e.step_index) for e in events] == [(e.kind, e.side, e.step_index) for e in standalone]
    assert max(abs(a.time - b.time) for a, b in zip(events, standalone)) < 1e-9
    assert backend.servo.stance_plans_late == 0 and backend.servo.swing_plans_late == 0


def test_the_sim_backends_samples_carry_the_gyro_and_the_simulated_boards_pipe_keeps_it():
    """Each sample's yaw_rate is the gyro's reading of the true rate (its bias and noise: within
    5 sigma of one 1 kHz sample), and the real-time board's pipe hands it over unchanged."""
    from lls_sim.mujoco_model.simulated_board import _unwire, _wire

    backend = MujocoBackend(1.0, seed=0)
    backend.arm()
    for _ in range(200):
        backend.begin_period()
        backend.end_period()
    update = backend.poll()
    gyro = backend.sim.design.gyro
    sigma = gyro.noise_density / (backend.sim.design.numerics.control_dt ** 0.5)
    pairs = [(s, t) for s, t in zip(update.samples, update.truths) if t is not None]
    assert len(pairs) >= 30
    for sample, truth in pairs:
        assert abs(sample.yaw_rate - truth.yaw_rate - gyro.bias) < 5 * sigma
    assert [s.yaw_rate for s in _unwire(_wire(update)).samples] == [s.yaw_rate for s in update.samples]


def test_the_sim_backend_takes_the_ground_truth_with_every_nth_sample_only():
    """truth_decimation 4: the first sample and every 4th after it carry the truth, the others None
    (the physics' truth sample is the costliest part of a sample; the bridge publishes what comes)."""
    backend = MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4)
    for _ in range(60):                   # 60 periods: 12 more samples after the initial one
        backend.begin_period()
        backend.end_period()
    update = backend.poll()
    assert len(update.samples) == len(update.truths) == 13
    assert [t is not None for t in update.truths] == [k % 4 == 0 for k in range(13)]
    for sample, truth in zip(update.samples, update.truths):
        if truth is not None:
            assert truth.time == sample.time
    with pytest.raises(ValueError, match='truth_decimation'):
        MujocoBackend(1.0, truth_decimation=0)


def _period_by_period(backend, host, periods):
    """The expectation of the lockstep fast path: ``periods`` periods stepped one at a time
    (begin_period, the hand-over due, end_period), each event answered by ``host`` after its
    period, its plans handed over ``DEFAULT_DELAY_PERIODS`` later (lls_control.plan_handover)."""
    from lls_control.plan_handover import PlanHandover

    handover = PlanHandover()
    for stance, swing in host.initial_plans().values():
        backend.load_plan(stance)
        backend.load_plan(swing)
    backend.arm()
    for period in range(periods):
        events = backend.begin_period()
        handover.expect(period, events)
        plans, missing = handover.release(period)
        assert not missing
        for plan in plans:
            backend.load_plan(plan)
        backend.end_period()
        for e in events:
            for plan in host.on_event(e):
                plan = handover.offer(plan)
                if plan is not None:
                    backend.load_plan(plan)
    return backend.poll()


def _sample_fields(sample):
    return (sample.time, sample.position.tolist(), sample.velocity.tolist(), sample.effort.tolist(),
            dict(sample.contacts), sample.step_index, sample.yaw_rate)


@pytest.mark.parametrize('plans_come', ['at_once', 'when_waited_for'])
def test_lockstep_runs_periods_in_c_with_the_samples_and_events_of_period_by_period_stepping(plans_come):
    """2 s of the bridge core over the MuJoCo backend (its periods in C between the hand-overs and the
    events, chunks of 1 to 1000 periods; the plans given at once or only once the stepping waits for
    them) give exactly the samples, ground truth and events of the same backend stepped period by
    period."""
    periods = 2000
    reference = MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4)
    expected = _period_by_period(reference, ControllerConfig().gait_controller(reference.gait), periods)
    backend = MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4)
    core = BridgeCore(backend, BridgeParams(lockstep=True))
    host = ControllerConfig().gait_controller(backend.gait)
    for stance, swing in host.initial_plans().values():
        core.on_plan(stance)
        core.on_plan(swing)
    core.arm(0.0)
    samples, truths, events, refusals, pending = [], [], [], [], []
    chunks = (1, 7, 20, 1000, 3, 5)         # chunk ends off and on the samples' periods
    calls = 0
    while core.periods < periods:
        core.step_lockstep(0.0, max_periods=min(chunks[calls % len(chunks)], periods - core.periods))
        calls += 1
        update = backend.poll()
        samples += update.samples
        truths += update.truths
        events += update.events
        refusals += update.refusals
        pending += [plan for e in update.events for plan in host.on_event(e)]
        if plans_come == 'at_once' or core.waiting is not None:
            for plan in pending:
                core.on_plan(plan)
            pending = []
    assert core.periods == periods and (core.waits == 0) == (plans_come == 'at_once')
    assert len(expected.events) > 20 and len(expected.samples) == 1 + periods // 5
    assert events == list(expected.events)
    assert [_sample_fields(s) for s in samples] == [_sample_fields(s) for s in expected.samples]
    assert truths == list(expected.truths)
    assert backend.servo.stance_plans_late == 0 and backend.servo.swing_plans_late == 0
    assert refusals == [] and expected.refusals == ()


def test_the_sim_backends_run_periods_loads_a_queued_plan_in_its_first_period_as_end_period_does():
    """A plan queued between two runs (not held for a hand-over: a swing plan re-targeting the swing
    leg's hip at once) reaches the servo in the first period run_periods steps, as with begin_period +
    end_period: the same samples after it, which differ from those without the plan."""
    import dataclasses

    def run(fast, plan):
        backend = MujocoBackend(1.0, seed=0)
        backend.arm()
        for chunk in (50, 100):
            if fast:
                assert backend.run_periods(chunk) == (chunk, ())
            else:
                for _ in range(chunk):
                    assert backend.begin_period() == ()
                    backend.end_period()
            if plan is not None:
                backend.load_plan(plan)
                plan = None
        return [_sample_fields(s) for s in backend.poll().samples]

    swing = ControllerConfig().gait_controller(MujocoBackend(1.0).gait).initial_plans()['right'][1]
    retarget = dataclasses.replace(swing, step_index=1, hip_target=swing.hip_target + 0.1)
    expected = run(False, retarget)
    assert run(True, retarget) == expected
    assert run(False, None) != expected


def _lockstep_core_run(backend, periods, schedule=None):
    """The bridge core over ``backend`` for ``periods`` periods in chunks of 20, the host's plans given
    at once; (samples, truths, events)."""
    core = BridgeCore(backend, BridgeParams(lockstep=True))
    host = ControllerConfig().gait_controller(backend.gait)
    for stance, swing in host.initial_plans().values():
        core.on_plan(stance)
        core.on_plan(swing)
    if schedule is not None:
        backend.want_samples(schedule)
    core.arm(0.0)
    samples, truths, events = [], [], []
    while core.periods < periods:
        core.step_lockstep(0.0, max_periods=min(20, periods - core.periods))
        update = backend.poll()
        samples += update.samples
        truths += update.truths
        events += update.events
        for plan in [plan for e in update.events for plan in host.on_event(e)]:
            core.on_plan(plan)
    return samples, truths, events


def test_the_sim_backend_takes_only_the_samples_its_schedule_names_and_the_gait_is_unchanged():
    """A schedule of every 4th and every 10th sample (the ground truth's and /clock's, when nobody
    takes /joint_states): 1.5 s of lockstep give exactly the samples k of the full run with k % 4 == 0
    or k % 10 == 0 (time, angles, torques, contacts, stance, gyro), the same ground truth with them
    and the same gait events; each rate is the encoders' difference since the last sample taken. No
    sample after the start's (taken when the backend is built) for an empty schedule, and the same events."""
    from lls_sim.bridge.sample_schedule import SampleSchedule

    periods = 1500
    full_samples, full_truths, full_events = _lockstep_core_run(
        MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4), periods)
    assert len(full_samples) == 1 + periods // 5 and len(full_events) > 10
    samples, truths, events = _lockstep_core_run(
        MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4), periods, SampleSchedule((4, 10)))
    wanted = [k for k in range(len(full_samples)) if k == 0 or k % 4 == 0 or k % 10 == 0]
    assert len(samples) == len(wanted) < len(full_samples) / 2
    fields = lambda s: (s.time, s.position.tolist(), s.effort.tolist(), dict(s.contacts), s.step_index,
                        s.yaw_rate)
    assert [fields(s) for s in samples] == [fields(full_samples[k]) for k in wanted]
    assert truths == [full_truths[k] for k in wanted]
    assert events == full_events
    for before, after in zip(samples, samples[1:]):
        rate = (after.position - before.position) / (after.time - before.time)
        assert after.velocity == pytest.approx(rate, rel=1e-9, abs=1e-9)
    none, _, events_without = _lockstep_core_run(
        MujocoBackend(1.0, seed=0, sample_decimation=5, truth_decimation=4), periods, SampleSchedule(()))
    assert [s.time for s in none] == [0.0] and events_without == full_events
