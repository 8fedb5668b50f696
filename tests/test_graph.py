"""The node graph run through scripts/run_stack.sh: the robot runs through ROS.

Each test starts the real graph (bridge with the MuJoCo backend, contact
detector, leg-angle planner, crank and swing controllers, supervisor) with
`ros2 run`, on a ROS domain of its own, and stops it by PID at the end.
Speeds are compared with the command and with the periodic gait of the
rigid-body model (the gait table), strides counted from the gait events.
"""
import csv
import json
import math
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest

from ros_processes import node_log, wait_for_line

REPO = Path(__file__).resolve().parent.parent
RUN_STACK = str(REPO / 'scripts' / 'run_stack.sh')

pytestmark = pytest.mark.ros


def read_steps(path):
    with open(path) as fh:
        return [{k: (v if k == 'side' else float(v)) for k, v in row.items()} for row in csv.DictReader(fh)]


def run_graph(processes, env, log_dir, *args, timeout=400.0, name='run_stack'):
    """Run the whole graph to completion; returns (exit code, summary dict or None)."""
    proc = processes.start(name, [RUN_STACK, '--log-dir', str(log_dir), *args], env)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f'run_stack.sh did not finish within {timeout} s')
    summary = log_dir / 'summary.json'
    return proc.returncode, (json.loads(summary.read_text()) if summary.exists() else None)


@pytest.fixture(scope='module')
def main_run(ros_env_factory, tmp_path_factory):
    """The main job: lockstep, 1.0 m/s, 22 s of robot time."""
    from ros_processes import ProcessGroup
    env = ros_env_factory.acquire()
    log_dir = tmp_path_factory.mktemp('main_run')
    group = ProcessGroup(log_dir / 'outer')
    try:
        code, summary = run_graph(group, env, log_dir, '--speed', '1.0', '--duration', '22')
        console = group.logs()['run_stack']
    finally:
        group.stop_all()
        ros_env_factory.release(env)
    (log_dir / 'console.txt').write_text(console)
    return code, summary, log_dir


def test_main_job_runs_60_strides_at_the_commanded_speed(main_run):
    code, summary, log_dir = main_run
    assert code == 0, (log_dir / 'supervisor.log').read_text()[-2000:]
    assert summary['sim_time'] >= 20.0
    assert summary['strides'] >= 60
    # The speed loop closed on the leg odometry: within 2 % of the command (0.928 m/s without it).
    assert abs(summary['mean_speed'] - 1.0) <= 0.02, summary
    # /odom, the robot's own estimate, against the ground truth over the same stances.
    assert abs(summary['odometry_speed'] / summary['mean_speed'] - 1.0) < 0.03, summary
    assert summary['stepping'] == 'lockstep'


def test_main_job_prints_a_progress_line_every_5_s_of_robot_time(main_run):
    _, summary, log_dir = main_run
    lines = re.findall(r'^progress: t=(\S+) of 22 s robot time, (\d+) strides, (\S+) m/s, (\S+)x real time$',
                       (log_dir / 'console.txt').read_text(), re.M)
    times = [float(t) for t, _, _, _ in lines]
    # One line at each 5 s mark of robot time, however far past it the supervisor's 50 ms tick comes
    # (0.3-2.8 s of robot time at the lockstep graph's 6-55x).
    assert times == [5.0, 10.0, 15.0, 20.0], times
    strides = [int(n) for _, n, _, _ in lines]
    assert strides == sorted(strides) and strides[-1] <= summary['strides']
    # the strides by then: the stride frequency times the robot time, within 2
    assert all(abs(n - summary['stride_frequency'] * t) <= 2 for t, n in zip(times, strides)), (times, strides)
    assert all(abs(float(v) - summary['mean_speed']) < 0.05 for _, _, v, _ in lines[1:])


def test_main_job_is_a_stable_periodic_gait(main_run):
    """No instability: every stride of the second half repeats the first half's."""
    _, _, log_dir = main_run
    steps = read_steps(log_dir / 'steps.csv')
    assert len(steps) >= 120
    half = steps[len(steps) // 2:]
    speeds = [s['mean_speed'] for s in half]
    periods = [s['stance_time'] for s in half]
    assert max(speeds) - min(speeds) < 0.15 * (sum(speeds) / len(speeds))
    assert max(periods) - min(periods) < 0.15 * (sum(periods) / len(periods))
    # Left and right stances alternate, as the LLS does.
    assert all(a['side'] != b['side'] for a, b in zip(steps, steps[1:]))
    # Touch-down angles stay near beta_des of the gait table at 1.0 m/s.
    from lls_control.gait_table import GaitTable
    beta_des = GaitTable.default().lookup(1.0).beta_des_td
    assert all(abs(s['beta_td'] - beta_des) < 0.1 for s in half)


def test_lockstep_steps_one_servo_period_per_millisecond_and_no_plan_is_late(main_run):
    """The servo runs every 1 ms period of robot time; in lockstep every plan is there by its touch-down."""
    _, summary, _ = main_run
    # The count and the physics time both come from the bridge's last /diagnostics (1 Hz of wall
    # time: in lockstep at 5x real time, up to 5 s of robot time before the summary's end). It can also
    # come after that end: the supervisor cuts the summary at the duration but finishes up to 50 ms of
    # wall time later (a fresh-clone run at 11x real time had its last one at 22.48 s of a 22 s run).
    bridge_time = float(summary['bridge']['time'])
    assert bridge_time > 0.0
    assert abs(summary['periods'] - 1000 * bridge_time) <= 1
    assert summary['plans_late'] == 0 and summary['plans_rejected'] == 0


def test_a_speed_step_settles_within_10_strides_through_the_graph(processes, ros_env, tmp_path):
    """/cmd_vel 1.0 -> 1.3 m/s: the planner node's transition (lls_control.speed_transition) brings every
    stride from the 10th after the command within 2 % of it, by the bridge's ground truth."""
    code, summary = run_graph(processes, ros_env, tmp_path, '--speed', '1.0', '--duration', '10',
                              '--speed-step', '3:1.3')
    assert code == 0
    steps = [s for s in read_steps(tmp_path / 'steps.csv') if s['t_td'] > 3.0]
    strides = [(a['mean_speed'] * a['stance_time'] + b['mean_speed'] * b['stance_time'])
               / (a['stance_time'] + b['stance_time']) for a, b in zip(steps[::2], steps[1::2])]
    assert len(strides) >= 14, strides
    assert max(abs(v / 1.3 - 1.0) for v in strides[10:]) < 0.02, strides
    assert abs(strides[0] - 1.0) < 0.05, strides          # the step did not come before the command
    assert summary['commanded_speed'] == pytest.approx(1.3)
    # The summary's speed is the new command's: measured from 10 strides after the step.
    assert summary['measured_from'] > 3.0 and abs(summary['mean_speed'] / 1.3 - 1.0) < 0.02, summary


def test_a_yaw_rate_step_through_the_graph_turns_the_robot_at_that_rate(processes, ros_env, tmp_path):
    """/cmd_vel angular.z 0 -> 0.5 rad/s at 3 s (issue 29's bar, 10 %): the summary's mean yaw rate by ground
    truth from 10 strides after the step, and the speed along the arc."""
    code, summary = run_graph(processes, ros_env, tmp_path, '--speed', '1.0', '--duration', '15',
                              '--yaw-rate-step', '3:0.5')
    assert code == 0
    assert summary['commanded_yaw_rate'] == 0.5 and summary['yaw_rate_source'] == 'ground truth'
    assert summary['mean_yaw_rate'] == pytest.approx(0.5, rel=0.10), summary
    assert summary['mean_speed'] == pytest.approx(1.0, rel=0.03) and summary['measured_from'] > 3.0


def test_the_path_follower_closes_a_2_m_square_through_the_graph_the_same_twice(processes, ros_env, tmp_path):
    """run_stack.sh --course square:2: pure pursuit on /odom; by ground truth the robot ends within 3 % of
    the 8 m path of its start (issue 29's bar), and the run ends where the follower says so. The planner
    plans each touch-down with the follower's answer to the stance before it (lls_control.command_gate),
    so the course run twice is the same run, step for step."""
    runs = []
    for k in range(2):
        log_dir = tmp_path / f'run{k}'
        code, summary = run_graph(processes, ros_env, log_dir, '--course', 'square:2', '--speed', '0.8',
                                  '--duration', '40', name=f'run_stack{k}')
        assert code == 0
        course = summary['course']
        assert course['done'] is True, course
        assert course['path_length'] == 8.0 and course['closure'] < 0.03 * 8.0, course
        assert summary['sim_time'] < 30.0                 # ended by the follower, not the duration
        planner_log = node_log(log_dir, 'leg_angle_planner')
        assert 'each touch-down waits for the /cmd_vel' in planner_log
        assert 'no /cmd_vel answered' not in planner_log        # every answer came, none by the timeout
        runs.append((log_dir / 'steps.csv').read_text())
    assert runs[0].count('\n') >= 40
    assert runs[1] == runs[0]


def test_graph_runs_up_a_slope_with_one_argument(processes, ros_env, tmp_path):
    """--incline 3: the bridge's plane tilted, the planner on the incline's gait table (with the level
    table the robot falls within 20 s there: lls_sim/test/test_mujoco_slope.py)."""
    code, summary = run_graph(processes, ros_env, tmp_path, '--incline', '3', '--duration', '12')
    assert code == 0, (tmp_path / 'supervisor.log').read_text()[-2000:]
    assert 'on a plane tilted by +3.00 deg' in node_log(tmp_path, 'bridge')
    from lls_control.gait_table import GaitTable
    level, incline = GaitTable.default(), GaitTable.from_csv(tmp_path / 'gait_table.csv')
    assert incline.speed_range != level.speed_range
    assert summary['strides'] >= 34
    assert abs(summary['mean_speed'] - 1.0) <= 0.03, summary


def test_graph_climbs_10_degrees_with_the_climbing_design(processes, ros_env, tmp_path):
    """--incline 10 --climb: the climbing design (30 mm crank) in the bridge, its feedback identified into
    the log directory for the planner, the stance yaw hold in the plans the board runs (without either the
    robot is lost on that slope within 10-20 s: lls_sim/test/test_mujoco_climb_design.py)."""
    code, summary = run_graph(processes, ros_env, tmp_path, '--incline', '10', '--climb', '--duration', '12')
    assert code == 0, (tmp_path / 'supervisor.log').read_text()[-2000:]
    assert 'on a plane tilted by +10.00 deg' in node_log(tmp_path, 'bridge')
    assert 'climbing 10 deg' in node_log(tmp_path, 'leg_angle_planner')
    from lls_control.climb_feedback import read_feedbacks
    (feedback,) = read_feedbacks(tmp_path / 'climb_feedback.json')
    assert feedback.crank_length == 0.03 and feedback.yaw_hold.enabled
    assert summary['strides'] >= 25
    assert 0.9 < summary['mean_speed'] < 1.1, summary            # the gait's speed up 10 deg (docs/slopes.md)
    assert abs(summary['heading_drift']) < math.radians(3.0), summary


def test_graph_runs_across_a_slope_with_one_more_argument(processes, ros_env, tmp_path):
    """--incline 1 --heading 90: the plane tilted with its uphill on the robot's right; the planner keeps
    the level table and steers the legs apart by the rigid-body traverse's steer (without steering the
    robot falls there: lls_sim/test/test_mujoco_slope.py)."""
    code, summary = run_graph(processes, ros_env, tmp_path, '--incline', '1', '--heading', '90',
                              '--duration', '12')
    assert code == 0, (tmp_path / 'supervisor.log').read_text()[-2000:]
    assert 'on a plane tilted by +1.00 deg, heading 90.0 deg from the uphill fall line' in \
        node_log(tmp_path, 'bridge')
    assert not (tmp_path / 'gait_table.csv').exists()
    steer = json.loads((tmp_path / 'steer.json').read_text())
    assert steer['across'] is True and 0.02 < steer['feedforward'] < 0.05
    assert f"heading hold: feed-forward {steer['feedforward']:+.5f} rad" in \
        node_log(tmp_path, 'leg_angle_planner')
    assert summary['strides'] >= 34
    assert abs(summary['heading_drift']) < math.radians(3.0), summary


@pytest.mark.parametrize('args, message', [
    (['--heading', '90'], "--heading needs --incline DEG (the running direction on that slope)"),
    (['--incline', '1', '--heading', '400'], "--heading must be a number of degrees in [-360, 360], got '400'"),
    (['--climb'], "--climb needs --incline DEG (the slope the climbing design climbs)"),
    (['--incline', '10', '--climb', '--heading', '90'], "--climb runs up the fall line only: drop --heading 90"),
])
def test_run_stack_refuses_a_bad_heading_before_starting_anything(ros_env, tmp_path, args, message):
    result = subprocess.run([RUN_STACK, *args, '--log-dir', str(tmp_path)], env=ros_env,
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr.strip() == f"run_stack.sh: {message}"
    assert 'started' not in result.stdout


@pytest.mark.parametrize('namespace', ['1robot', 'r1/', 'r__1', 'r-1'])
def test_run_stack_refuses_a_namespace_that_is_not_a_ros_name(ros_env, tmp_path, namespace):
    result = subprocess.run([RUN_STACK, '--namespace', namespace, '--log-dir', str(tmp_path)], env=ros_env,
                            capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr.strip().startswith('run_stack.sh: --namespace must be a ROS name')
    assert result.stderr.strip().endswith(f"got '{namespace}'") and '\n' not in result.stderr.strip()
    assert 'started' not in result.stdout


def test_two_namespaced_robots_on_one_domain_each_run_at_their_own_speed(processes, ros_env, tmp_path):
    """Issue 30's bar: r1 at 0.8 m/s and r2 at 1.2 m/s, started together on one domain, in lockstep:
    no cross-talk (each summary within 1 % of its own command, each bridge stepped by its own graph),
    each with a log directory of its own though both start in the same second."""
    out = {}
    for ns, speed in (('r1', '0.8'), ('r2', '1.2')):
        out[ns] = processes.start(f'run_{ns}', [RUN_STACK, '--namespace', ns, '--speed', speed, '--duration', '10',
                                                '--summary-json', str(tmp_path / f'{ns}.json')], ros_env)
    for proc in out.values():
        proc.wait(timeout=400)
    logs = processes.logs()
    dirs = {ns: re.search(r' logs=(\S+)$', logs[f'run_{ns}'], re.M).group(1) for ns in out}
    try:
        assert dirs['r1'] != dirs['r2']
        for ns, speed in (('r1', 0.8), ('r2', 1.2)):
            assert out[ns].returncode == 0, logs[f'run_{ns}'][-2000:]
            summary = json.loads((tmp_path / f'{ns}.json').read_text())
            assert summary['mean_speed'] == pytest.approx(speed, rel=0.01), (ns, summary)
            assert summary['strides'] >= 20, (ns, summary)
            bridge_log = node_log(dirs[ns], 'bridge')
            # armed once, by its own supervisor; the node's logger name carries its namespace
            assert bridge_log.count(f'[{ns}.bridge]: armed: the servo drives the motors') == 1, bridge_log
    finally:
        for d in dirs.values():
            shutil.rmtree(d, ignore_errors=True)


def test_run_stack_refuses_an_incline_without_a_gait_before_starting_anything(ros_env, tmp_path):
    result = subprocess.run([RUN_STACK, '--incline', '8', '--log-dir', str(tmp_path)], env=ros_env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().startswith('run_stack.sh: --incline 8: lls_analysis: error: no periodic gait')
    assert 'started' not in result.stdout


def test_two_lockstep_runs_give_identical_gait_events(processes, ros_env, tmp_path):
    """Same seed, same gait events to the last digit, twice in the default layout (the bridge and the
    controllers in one process), then composed, and one process per node."""
    runs = []
    for k, extra in enumerate(([], [], ['--composed'], ['--separate'])):
        log_dir = tmp_path / f'run{k}'
        code, _ = run_graph(processes, ros_env, log_dir, '--duration', '3', '--seed', '7', *extra,
                            name=f'run_stack{k}')
        assert code == 0
        runs.append((log_dir / 'steps.csv').read_text())
    assert runs[0].count('\n') >= 10
    # Every layout: the same steps, to the last digit (the supervisor counts the run from the
    # robot time the bridge's arm reply gives, and cuts it at the duration).
    for other in runs[1:]:
        assert other == runs[0]
    # The standalone loop (the same servo and gait controller without ROS) gives the same gait events.
    from lls_sim.mujoco_model.runner import RunConfig, run
    standalone = run(RunConfig(speed=1.0, duration=3.0, seed=7, record=False))
    touchdowns = {e.step_index: (e.side, e.time) for e in standalone.events if e.kind.value == 'touchdown'}
    graph = read_steps(tmp_path / 'run0' / 'steps.csv')
    assert len(graph) >= 10
    for step in graph:
        side, t_td = touchdowns[int(step['step'])]
        assert step['side'] == side and abs(step['t_td'] - t_td) < 0.001 + 1e-9, (step, side, t_td)


def test_killing_a_controller_stops_the_graph_and_zeroes_the_motors(processes, ros_env, tmp_path):
    record = tmp_path / 'run.mcap'
    # long enough for the echo below at any speed (55x real time here: 60 s of robot time last 1.1 s)
    proc = processes.start('run_stack', [RUN_STACK, '--log-dir', str(tmp_path), '--duration', '3000', '--separate',
                                         '--record', str(record)], ros_env)
    wait_for_line(tmp_path / 'supervisor.log', r'bridge armed', timeout=60, process=proc)
    # The gait events are on the graph while it runs (the user's debugging view).
    echo = subprocess.run(['ros2', 'topic', 'echo', '/gait_events', '--once'], env=ros_env,
                          capture_output=True, text=True, timeout=60)
    assert echo.returncode == 0, echo.stderr
    assert re.search(r'^leg: [01]$', echo.stdout, re.M) and re.search(r'^step_index: \d+$', echo.stdout, re.M)
    assert re.search(r'^beta: [0-9.]+$', echo.stdout, re.M)
    pid = int(re.search(r'started crank_controller \(pid (\d+)', (proc_log := processes.logs()['run_stack'])).group(1))
    killed_at = time.time()
    os.kill(pid, signal.SIGKILL)
    proc.wait(timeout=30)
    out = processes.logs()['run_stack']
    assert proc.returncode != 0
    assert "node 'crank_controller' died" in out
    bridge_log = node_log(tmp_path, 'bridge')
    stamps = [float(m.group(1)) for m in re.finditer(r'\[(\d+\.\d+)\] \[bridge\]: .*zero torque', bridge_log)]
    assert [t for t in stamps if t > killed_at], bridge_log[-2000:]
    # Nothing of the graph is left running.
    for name in ('bridge', 'contact_detector', 'leg_angle_planner', 'swing_controller', 'supervisor'):
        m = re.search(rf'started {name} \(pid (\d+)', proc_log)
        with pytest.raises(ProcessLookupError):
            os.kill(int(m.group(1)), 0)
    # The recording survived the abnormal stop and holds the graph's topics.
    from mcap_ros2.reader import read_ros2_messages
    topics = {}
    for msg in read_ros2_messages(str(record)):
        topics[msg.channel.topic] = topics.get(msg.channel.topic, 0) + 1
    assert topics.get('/gait_events', 0) >= 2 and topics.get('/joint_states', 0) >= 100, topics


def test_a_stalled_controller_is_named_late_in_lockstep(processes, ros_env, tmp_path):
    """Lockstep waits for a silent node at the next touch-down and names it after lockstep_timeout."""
    proc = processes.start('run_stack', [RUN_STACK, '--log-dir', str(tmp_path), '--duration', '3000', '--separate'],
                           ros_env)
    wait_for_line(tmp_path / 'supervisor.log', r'bridge armed', timeout=60, process=proc)
    pid = int(re.search(r'started crank_controller \(pid (\d+)', processes.logs()['run_stack']).group(1))
    os.kill(pid, signal.SIGSTOP)          # alive (run_stack does not stop the graph), but silent
    try:
        late = wait_for_line(tmp_path / 'bridge.log', r'lockstep: late node\(s\) (\S+): no plan for (.*) after '
                             r'(\S+) s', timeout=30, process=proc)
    finally:
        os.kill(pid, signal.SIGCONT)
    assert late.group(1) == 'crank_controller' and float(late.group(3)) >= 2.0
    assert proc.poll() is None            # a late node is waited for, not a crash


def realtime_run(processes, env, log_dir, pauses=(), duration='12'):
    """A real-time run; each of ``pauses`` = (node, seconds after arming, stopped for [s]) SIGSTOPs that
    node then, in the order given."""
    proc = processes.start('run_stack', [RUN_STACK, '--log-dir', str(log_dir), '--mode', 'realtime',
                                         '--duration', duration], env)
    if pauses:
        wait_for_line(log_dir / 'supervisor.log', r'bridge armed', timeout=60, process=proc)
        armed = time.monotonic()
    for name, after, length in pauses:
        time.sleep(max(0.0, armed + after - time.monotonic()))
        pid = int(re.search(rf'started {name} \(pid (\d+)', processes.logs()['run_stack']).group(1))
        os.kill(pid, signal.SIGSTOP)
        time.sleep(length)
        os.kill(pid, signal.SIGCONT)
    try:
        proc.wait(timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail('run_stack.sh did not finish')
    summary = log_dir / 'summary.json'
    return proc.returncode, (json.loads(summary.read_text()) if summary.exists() else None)


def test_a_gain_set_while_the_robot_runs_is_in_the_next_plan_and_a_bad_one_is_refused(processes, ros_env,
                                                                                      ros_env_factory, tmp_path):
    """Issue 30's bar: ``ros2 param set /crank_controller kp 7.0`` during a real-time run succeeds and
    the stance plans then carry it; ``gains.c1 5.0`` on the planner is refused with the range. The run is
    long enough for any load; once the checks are done run_stack.sh is stopped (SIGTERM)."""
    proc = processes.start('run_stack', [RUN_STACK, '--log-dir', str(tmp_path), '--mode', 'realtime',
                                         '--duration', '300'], ros_env)
    wait_for_line(tmp_path / 'supervisor.log', r'bridge armed', timeout=60, process=proc)

    def ros2(*args):
        return subprocess.run(['ros2', *args], env=ros_env, capture_output=True, text=True, timeout=60)

    tuned = ros2('param', 'set', '/crank_controller', 'kp', '7.0')
    assert tuned.returncode == 0 and tuned.stdout.strip() == 'Set parameter successful', tuned
    kps = []
    deadline = time.monotonic() + 120.0     # the run lasts 300 s; a loaded machine's CLI can be slow
    while not kps or kps[-1] != 7.0:        # the latest plan is re-sent every 0.1 s until the next stance's
        assert time.monotonic() < deadline, kps
        # volatile: a plan sent from now on, not the publisher's transient-local history of older ones
        echo = ros2('topic', 'echo', '/crank_controller/stance_plan', '--once', '--qos-durability', 'volatile')
        found = re.search(r'^kp: (\S+)$', echo.stdout, re.M)
        kps.append(float(found.group(1)) if found else echo.stderr.strip()[-200:])
    assert ros2('param', 'get', '/crank_controller', 'kp').stdout.strip() == 'Double value is: 7.0'
    dump = ros2('param', 'dump', '/crank_controller')
    assert dump.returncode == 0, dump
    refused = ros2('param', 'set', '/leg_angle_planner', 'gains.c1', '5.0')
    assert refused.returncode == 1
    assert refused.stderr.strip() == 'Setting parameter failed: Parameter gains.c1 out of range Min: -1.0, Max: 1.0, value: 5.0'
    fixed = ros2('param', 'set', '/bridge', 'backend', 'serial')
    assert fixed.returncode == 1 and 'read-only' in fixed.stderr, fixed
    assert proc.poll() is None, processes.logs()['run_stack'][-2000:]      # still running: nothing failed
    # SIGTERM to run_stack.sh alone (it stops the graph, bridge first, as on Ctrl-C): a shell started with
    # SIGINT ignored, as a background job is, cannot trap SIGINT, and CI may start the suite that way
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=120) == 130, processes.logs()['run_stack'][-2000:]
    assert 'interrupted: stopping the graph' in processes.logs()['run_stack']
    assert 'tuned kp = 7.0 (from the next plan)' in (tmp_path / 'crank_controller.log').read_text()
    # The dump is a parameters file: a new crank_controller started on it (alone, on a domain of its
    # own) has the tuned gain.
    (tmp_path / 'tuned.yaml').write_text(dump.stdout)
    alone = ros_env_factory.acquire()
    try:
        node = processes.start('tuned_crank', ['ros2', 'run', 'lls_control', 'crank_controller', '--ros-args',
                                               '--params-file', str(tmp_path / 'tuned.yaml')], alone)
        got = subprocess.run(['ros2', 'param', 'get', '/crank_controller', 'kp'], env=alone,
                             capture_output=True, text=True, timeout=60)
        processes.stop(node)
    finally:
        ros_env_factory.release(alone)
    assert got.stdout.strip() == 'Double value is: 7.0', got


def test_a_node_stopped_for_100_ms_in_real_time_leaves_the_robot_running(processes, ros_env, tmp_path):
    """The planner stopped for 100 ms, then the swing controller: no safe stop, the gait goes on."""
    code, summary = realtime_run(processes, ros_env, tmp_path, duration='10',
                                 pauses=[('leg_angle_planner', 2.5, 0.1), ('swing_controller', 5.0, 0.1)])
    bridge_log = node_log(tmp_path, 'bridge')
    assert 'safe stop' not in bridge_log, bridge_log[-2000:]
    assert code == 0 and summary['strides'] >= 22, summary      # about 3 strides per second
    assert abs(summary['mean_speed'] - 1.0) <= 0.10, summary


def test_a_controller_stopped_for_1_s_in_real_time_is_a_safe_stop_naming_it(processes, ros_env, tmp_path):
    code, _ = realtime_run(processes, ros_env, tmp_path, pauses=[('crank_controller', 2.0, 1.0)], duration='8')
    bridge_log = node_log(tmp_path, 'bridge')
    assert re.search(r'motors at zero torque \(no plans from crank_controller for 0\.5 s: safe stop', bridge_log), \
        bridge_log[-2000:]
    assert 'swing_controller for' not in bridge_log


@pytest.mark.parametrize('pkg,exe,args,needle', [
    ('lls_control', 'leg_angle_planner', ['-p', 'gains.c1:=0.9', '-p', 'gains.c2:=0.5'],
     r"parameters: 'gains\.c1' \+ 'gains\.c2' = 1\.4.*allowed \[-0\.99, 0\.99\]"),
    ('lls_control', 'leg_angle_planner', ['-p', 'ramp.slow_speed:=1.2'],
     r"parameters ramp\.\*: SpeedRamp needs 0 < slow_speed < fast_speed, got 1\.2, 1\.0 m/s"),
    ('lls_control', 'crank_controller', ['-p', 'omega:=-1.0'], r"'omega' = -1\.0 is out of range: allowed \[0, 200\]"),
    ('lls_sim', 'bridge', ['-p', 'backend:=warp_drive'], r"'backend' = 'warp_drive' is not allowed: expected one of 'mujoco', 'serial'"),
    ('lls_sim', 'bridge', ['-p', 'incline:=2.0'], r"'incline' = 2\.0 is out of range: allowed \[-1\.5708, 1\.5708\]"),
    ('lls_control', 'swing_controller', ['-p', 'kp:=true'], r"'kp' = True has the wrong type"),
    ('lls_control', 'leg_angle_planner', ['-p', 'climb_feedback:=packaged', '-p', 'climb_incline:=0.1'],
     r"'climb_feedback' = 'packaged', 'climb_incline', and the robot's crank \(robot, climbing_design\): no climb "
     r"feedback for 5\.72958 deg with a 15 mm crank \(identified: 2\.5 deg / 30 mm"),
    ('lls_control', 'leg_odometry', ['-p', 'robot:=/no/such/robot.yaml'],
     r"parameters robot = '/no/such/robot\.yaml', climbing_design = False: .*No such file"),
    ('lls_sim', 'bridge', ['-p', 'climb_start:=packaged', '-p', 'incline:=0.1'],
     r"'climb_start' = 'packaged', 'incline': no climb feedback for 5\.72958 deg with a 30 mm crank"),
])
def test_bad_parameters_stop_the_node_at_start(ros_env, pkg, exe, args, needle):
    result = subprocess.run(['ros2', 'run', pkg, exe, '--ros-args', *args], env=ros_env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert re.search(needle, lines[0]), lines[0]


def test_run_stack_rejects_an_unknown_backend(ros_env):
    result = subprocess.run([RUN_STACK, '--backend', 'warp'], env=ros_env, capture_output=True,
                            text=True, timeout=30)
    assert result.returncode == 2
    assert "--backend must be mujoco or serial, got 'warp'" in result.stderr


def test_run_stack_rejects_a_recording_it_cannot_write_before_starting_anything(ros_env, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('')
    result = subprocess.run([RUN_STACK, '--record', str(blocker / 'run.mcap'), '--log-dir', str(tmp_path / 'logs')],
                            env=ros_env, capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("run_stack.sh: --record: cannot write the recording")
    assert 'started' not in result.stdout


def test_run_stack_rejects_an_incline_beyond_90_degrees(ros_env):
    result = subprocess.run([RUN_STACK, '--incline', '95'], env=ros_env, capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert "--incline must be a number of degrees in [-90, 90], got '95'" in result.stderr


def test_run_stack_rejects_a_bad_rt_priority(ros_env):
    result = subprocess.run([RUN_STACK, '--rt-priority', '120'], env=ros_env, capture_output=True,
                            text=True, timeout=30)
    assert result.returncode == 2
    assert "--rt-priority must be auto, off or an integer in [1, 99], got '120'" in result.stderr


def test_a_bad_rt_priority_in_the_environment_stops_the_node_at_start(ros_env):
    env = dict(ros_env, LLS_RT_PRIORITY='high')
    result = subprocess.run(['ros2', 'run', 'lls_control', 'contact_detector'], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert result.stderr.strip() == ('contact_detector: LLS_RT_PRIORITY must be an integer in [1, 99] '
                                     "or \"off\", got 'high'"), result.stderr
