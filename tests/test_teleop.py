"""``ros2 run lls_control teleop_keyboard`` driven through a pty: its keys come out as TwistStampeds on /cmd_vel."""
import os
import pty
import re
import select
import subprocess
import time

import pytest

pytestmark = pytest.mark.ros


def _read_until(fd, needle: bytes, timeout: float) -> bytes:
    out, end = b'', time.monotonic() + timeout
    while needle not in out and time.monotonic() < end:
        if select.select([fd], [], [], 0.2)[0]:
            try:
                out += os.read(fd, 4096)
            except OSError:
                break
    return out


def test_keys_typed_into_its_terminal_publish_teleop_twist_keyboards_twists(ros_env):
    master, slave = pty.openpty()
    teleop = subprocess.Popen(['ros2', 'run', 'lls_control', 'teleop_keyboard', '--ros-args', '-p', 'forward_speed:=1.2',
                               '-p', 'turn:=0.4'], stdin=slave, stdout=slave, stderr=subprocess.PIPE, env=ros_env)
    os.close(slave)
    echo = None
    try:
        assert b'CTRL-C to quit' in _read_until(master, b'CTRL-C to quit', 30.0)
        echo = subprocess.Popen(['ros2', 'topic', 'echo', '/cmd_vel', 'geometry_msgs/msg/TwistStamped', '--once'],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=ros_env, text=True)
        end = time.monotonic() + 30.0
        while echo.poll() is None and time.monotonic() < end:    # 'u': forward and left, until one is seen
            os.write(master, b'u')
            time.sleep(0.2)
        out = echo.communicate(timeout=10)[0]
        assert re.search(r'linear:\s*\{?\s*x: 1\.2\b', out), out
        assert re.search(r'angular:.*z: 0\.4\b', out, re.S), out
        assert re.search(r"frame_id: '?base_link", out), out
        os.write(master, b'\x03')                                # Ctrl-C in raw mode: a byte, not a signal
        assert teleop.wait(timeout=20) == 0
    finally:
        for proc in (teleop, echo):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()
        os.close(master)
