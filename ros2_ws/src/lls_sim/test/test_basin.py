"""The basin of stability's pieces: perturbations, both models' trials, the fit, and the run at scale."""
import math

import numpy as np
import pytest

from lls_control.conventions import velocity_from_heading
from lls_sim.basin.monte_carlo import Row, fit_logistic, limit_95, monte_carlo, tasks
from lls_sim.basin import mujoco_trial
from lls_sim.basin.mujoco_trial import TrialSpec, run_trial
from lls_sim.basin.perturbation import KINDS, MAX_SIZE, Perturbation, sample
from lls_sim.basin.rigid_trial import RigidTrialSpec, perturbed_state, rigid_trial

M, I = 1.5, 0.00894


def test_impulses_change_the_touchdown_state_by_impulse_over_mass_or_inertia():
    z = np.array([1.0, 0.16, 0.3, -0.9, 1.04])
    lateral = perturbed_state(z, Perturbation("lateral", 0.15, 0.0), M, I)
    before = velocity_from_heading(1.0, 0.16, 0.3)
    after = velocity_from_heading(lateral[0], lateral[1], 0.3)
    # The body's left axis at yaw 0.3 in the paper frame (x right, y forward): (-cos 0.3, -sin 0.3).
    assert after - before == pytest.approx(0.1 * np.array([-math.cos(0.3), -math.sin(0.3)]), abs=1e-12)
    assert perturbed_state(z, Perturbation("yaw", 0.01, 0.0), M, I)[3] == pytest.approx(-0.9 + 0.01 / I)
    assert perturbed_state(z, Perturbation("speed", -0.3, 0.0), M, I)[0] == pytest.approx(1.0 - 0.2)


def test_the_rigid_model_recovers_from_nothing_and_not_from_a_large_push():
    assert rigid_trial(RigidTrialSpec(1.0, Perturbation("lateral", 0.0, 0.0)))
    assert not rigid_trial(RigidTrialSpec(1.0, Perturbation("lateral", MAX_SIZE["lateral"], 0.0)))


def test_the_robot_recovers_from_nothing_and_not_from_a_large_push():
    calm = run_trial(TrialSpec(1.0, Perturbation("lateral", 0.0, 0.5), settle=2.0, recovery=2.0))
    assert calm.recovered and calm.speed_after == pytest.approx(calm.speed_before, rel=0.05)
    hard = run_trial(TrialSpec(1.0, Perturbation("lateral", MAX_SIZE["lateral"], 0.5), settle=2.0, recovery=2.0))
    assert not hard.recovered and hard.reason


def _trial_from_t0(spec: TrialSpec) -> tuple:
    """The trial of mujoco_trial's docstring run in one pass from t = 0, written out here (no snapshot):
    settle, push at the phase of the stride after the first left touch-down at or after ``settle`` with
    two strides before it, recover; (recovered, reason, speed before, speed after)."""
    from lls_control.contact_events import EventKind
    from lls_control.controller_config import ControllerConfig
    from lls_control.gait_planner import initial_gait
    from lls_control.gait_table import GaitTable
    from lls_sim.mujoco_model.robot_sim import RobotSim
    from lls_sim.mujoco_model.runner import check_physical
    from lls_sim.mujoco_model.sim_loop import SimLoop

    table, config = GaitTable.default(), ControllerConfig()
    sim = RobotSim(seed=spec.seed)
    loop = SimLoop(sim, initial_gait(table, spec.speed, config.speed_loop), config, table=table,
                   commanded=spec.speed)
    marks, push_at, end, pushed_mark, last_event = [], math.inf, math.inf, None, 0.0
    while sim.time < end:
        stop_time = min(end, push_at if pushed_mark is None else math.inf)
        before = len(loop.events)
        loop.advance(2**62, stop_time, 50, 0)
        events = loop.events[before:]
        for e in events:
            last_event = sim.time
            if e.kind == EventKind.TOUCHDOWN and e.side == "left":
                marks.append((e.time, float(sim.data.qpos[0]), float(sim.data.qpos[1])))
                if math.isinf(push_at) and e.time >= spec.settle and len(marks) >= 3:
                    push_at = e.time + spec.perturbation.phase * (marks[-1][0] - marks[-2][0])
                    end = push_at + spec.recovery
        if pushed_mark is None and sim.time >= push_at:
            mujoco_trial._push(sim, spec.perturbation)
            pushed_mark = len(marks)
        if loop.period % 50 == 0 and check_physical(sim, last_event):
            return False, check_physical(sim, last_event), math.nan, math.nan
    speed = [math.hypot(b[1] - a[1], b[2] - a[2]) / (b[0] - a[0])
             for a, b in ((marks[pushed_mark - 3], marks[pushed_mark - 1]), (marks[-3], marks[-1]))]
    if abs(speed[1] / speed[0] - 1.0) > spec.tolerance:
        return False, f"speed {speed[1]:.3f} m/s after, {speed[0]:.3f} before", speed[0], speed[1]
    return True, "", speed[0], speed[1]


def test_trials_from_the_shared_settled_start_are_the_trials_from_t0_to_the_bit():
    """run_trial restores one settled start per speed: after other trials ran on it, each result is
    the one-pass run's (a fall, a recovery, one pushed at the very start of the stride)."""
    mujoco_trial.settled_gait.cache_clear()
    specs = [TrialSpec(1.0, Perturbation("lateral", 0.55, 0.3), settle=2.0, recovery=1.5),
             TrialSpec(1.0, Perturbation("yaw", 0.01, 0.9), settle=2.0, recovery=1.5),
             TrialSpec(1.0, Perturbation("speed", -0.2, 0.0), settle=2.0, recovery=1.5)]
    got = [run_trial(s) for s in specs] + [run_trial(specs[0])]
    assert mujoco_trial.settled_gait.cache_info().misses == 1
    want = [_trial_from_t0(s) for s in specs] + [_trial_from_t0(specs[0])]
    for r, w in zip(got, want):
        assert (r.recovered, r.reason) == w[:2]
        assert [repr(r.speed_before), repr(r.speed_after)] == [repr(w[2]), repr(w[3])]
    assert {w[0] for w in want} == {True, False}


def test_the_logistic_fit_recovers_a_known_curve():
    rng = np.random.default_rng(1)
    sizes = rng.uniform(0.0, 0.6, 4000)
    p = 1.0 / (1.0 + np.exp((sizes - 0.3) / 0.03))
    recovered = rng.uniform(size=sizes.size) < p
    s50, w = fit_logistic(sizes, recovered)
    assert s50 == pytest.approx(0.3, abs=0.01) and w == pytest.approx(0.03, rel=0.15)
    rows = [Row(1.0, "lateral", float(s), 0.0, bool(r), "", True) for s, r in zip(sizes, recovered)]
    assert limit_95(rows, 1.0, "lateral", "mujoco") == pytest.approx(0.3 - 0.03 * math.log(19), abs=0.015)
    assert math.isinf(limit_95(rows, 1.0, "lateral", "rigid"))          # nothing failed: beyond the range


def test_trials_are_reproducible_and_cover_each_kind():
    a, b = tasks([0.8, 1.2], 200), tasks([0.8, 1.2], 200)
    assert a == b and len(a) == 2 * 201
    assert {p.kind for _, p, _ in a} == set(KINDS)
    assert sample("speed", 100, 3) != sample("speed", 100, 4)
    sizes = [p.size for p in sample("speed", 400, 0)]
    assert min(sizes) < -0.5 * MAX_SIZE["speed"] and max(sizes) > 0.5 * MAX_SIZE["speed"]


def test_the_monte_carlo_through_a_dask_local_cluster_gives_the_local_pools_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    local = monte_carlo([1.0], 3, tmp_path / "local", workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster:
        remote = monte_carlo([1.0], 3, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert len(remote) == 3 and remote == local
