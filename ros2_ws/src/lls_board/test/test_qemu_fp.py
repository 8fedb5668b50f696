"""The same doubles on the host and on the board's Cortex-M7 (QEMU mps2-an500).

firmware/test/qemu/test_fp_same.c sums 0.5 (1 - q) - 0.02 qd + sin(q) over 1000
points and prints the sum with printf("%.17g"). It is built twice by
scripts/build_firmware.sh, with -O2 -ffp-contract=off on both sides:
  - for the host (glibc, x86-64): ros2_ws/build_firmware/host_tests/test_fp_same
  - for the board (newlib, Cortex-M7 FPv5-D16, hard float):
    ros2_ws/build_firmware/mps2_an500/qemu_tests/test_fp_same.elf, run under
    qemu-system-arm -machine mps2-an500 with semihosting (scripts/run_qemu_test.sh),
    whose exit status is the program's.
Both must print the same 17-digit string, 707.52692033131461
(docs: firmware-toolchain.md).

The QEMU half is skipped only where qemu-system-arm is missing and the
environment variable CI is not set; in CI a missing QEMU (or cross compiler) fails.
No test here asserts a wall-clock duration (the subprocess timeouts only stop a
hung build or emulator).
"""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[4]
BUILD = ROOT / "ros2_ws" / "build_firmware"
HOST_EXE = BUILD / "host_tests" / "test_fp_same"
BOARD_ELF = BUILD / "mps2_an500" / "qemu_tests" / "test_fp_same.elf"
EXPECTED = "707.52692033131461"
APT_LINE = "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
SUM_RE = re.compile(r"^fp_same sum (\S+)$", re.MULTILINE)


def _printed_sum(output: str) -> str:
    found = SUM_RE.findall(output)
    assert len(found) == 1, f"expected one 'fp_same sum' line, got:\n{output}"
    return found[0]


@pytest.fixture(scope="module")
def firmware_build():
    """Run scripts/build_firmware.sh once (host part always, board part when the
    cross compiler is there); returns its output."""
    proc = subprocess.run(
        [str(ROOT / "scripts" / "build_firmware.sh")],
        cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=1800,
    )
    assert proc.returncode == 0, f"build_firmware.sh failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def host_sum(firmware_build):
    proc = subprocess.run(
        [str(HOST_EXE)], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, f"host test_fp_same failed:\n{proc.stdout}\n{proc.stderr}"
    return _printed_sum(proc.stdout)


def test_host_prints_the_expected_sum(host_sum):
    assert host_sum == EXPECTED


def test_qemu_cortex_m7_prints_the_host_sum(firmware_build, host_sum):
    if shutil.which("qemu-system-arm") is None:
        message = f"qemu-system-arm not found; to run this test: {APT_LINE}"
        if os.environ.get("CI"):
            pytest.fail(message + " (CI is set: not skipping)")
        pytest.skip(message)
    assert BOARD_ELF.is_file(), (
        f"{BOARD_ELF} was not built (no arm-none-eabi-gcc with newlib?); {APT_LINE}\n{firmware_build}"
    )
    proc = subprocess.run(
        [str(ROOT / "scripts" / "run_qemu_test.sh"), "--icount", "--timeout", "120", str(BOARD_ELF)],
        cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, (
        f"test_fp_same.elf exited {proc.returncode} under QEMU (124: timeout, 1: fault or a wrong sum):\n"
        f"{proc.stdout}\n{proc.stderr}"
    )
    board_sum = _printed_sum(proc.stdout)
    assert board_sum == host_sum, f"board {board_sum} != host {host_sum}"
    assert board_sum == EXPECTED
