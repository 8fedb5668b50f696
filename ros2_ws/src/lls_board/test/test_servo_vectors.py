"""The board's binary computes what the sim ran, bit for bit: the servo over recorded test vectors.

A vector (lls_sim.board.servo_vectors, which documents the format) is every call the
MuJoCo loop made to the firmware's servo over a run, and the CRC-32 of everything
the servo answered there (events, plan verdicts, the four setpoints of every period,
the final counters), in the sim's servo: the host library liblls_firmware.so the
loop calls through ctypes (built by colcon). firmware/test/qemu/test_servo_vectors.c
makes the same calls and prints its CRC; it is built by scripts/build_firmware.sh
  - for the host (glibc, x86-64, -O2): ros2_ws/build_firmware/host_tests/test_servo_vectors
  - for the board (newlib, Cortex-M7 FPv5-D16 hard float, -O2):
    ros2_ws/build_firmware/mps2_an500/qemu_tests/test_servo_vectors.elf, run under
    QEMU's mps2-an500 (scripts/run_qemu_test.sh ... -append FILE: the file name is the
    semihosting command line, the file is read with semihosting file I/O).
Both must print the recorded CRC, for the four stored vectors
(firmware/test/vectors: 20 s each at 0.6, 1.0 and 1.4 m/s on the level and of the
climbing design up 10 deg) and for a short vector recorded here from today's MuJoCo
loop (so that a change to the sim since the stored ones were made is covered too).

No tolerance anywhere: the servo's libm calls are ceil, fabs and isfinite (exact in
every library) and pow, only in the hermite crank reset profile, which none of these
runs uses (the vectors' flag says so, and a test checks it). With it, the sim's
library (colcon, no -O: glibc's pow(s, 2.0)) and the -O2 builds (GCC folds
pow(s, 2.0) to s * s) differ in the last bits of the crank setpoint in a few periods
(seen: 6 of 20000, <= 5e-14 relative); a hermite vector would need the crank
position and velocity compared within 1e-12 relative instead of by CRC.

A stored vector that no longer matches means the servo's sources changed: regenerate
them (python -m lls_sim.board.servo_vectors record). The QEMU half is skipped only where
qemu-system-arm is missing and the environment variable CI is not set; in CI a missing
QEMU (or cross compiler) fails. No test asserts a wall-clock duration (the timeouts
only stop a hung build or emulator).
"""

import lzma
import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import pytest

from lls_sim.board import servo_vectors as sv

ROOT = Path(__file__).resolve().parents[4]
BUILD = ROOT / "ros2_ws" / "build_firmware"
HOST_EXE = BUILD / "host_tests" / "test_servo_vectors"
BOARD_ELF = BUILD / "mps2_an500" / "qemu_tests" / "test_servo_vectors.elf"
VECTOR_DIR = ROOT / "ros2_ws" / "src" / "lls_board" / "firmware" / "test" / "vectors"
APT_LINE = "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
RESULT_RE = re.compile(r"^servo_vectors (\S+): output (\d+) B crc 0x([0-9a-f]{8}) recorded (\d+) B crc "
                       r"0x([0-9a-f]{8}) (OK|MISMATCH)$", re.MULTILINE)
NAMES = sorted(sv.VECTORS)


@pytest.fixture(scope="module")
def firmware_build():
    """scripts/build_firmware.sh once (the host part always, the board part where the cross compiler is)."""
    proc = subprocess.run([str(ROOT / "scripts" / "build_firmware.sh")], cwd=ROOT, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=1800)
    assert proc.returncode == 0, f"build_firmware.sh failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def vectors(tmp_path_factory):
    """{name: (the plain vector file the C program reads, its VectorInfo)} of the stored vectors."""
    out = tmp_path_factory.mktemp("servo_vectors")
    found = {}
    for path in sv.stored_vectors(VECTOR_DIR):
        name = path.name[:-len(sv.SUFFIX)]
        plain = sv.expand(path, out / f"{name}.svec")
        found[name] = (plain, sv.info(plain.read_bytes()))
    return found


@pytest.fixture(scope="module")
def fresh_vector(tmp_path_factory):
    """A 1 s vector of the level loop at 1.0 m/s, recorded now from MuJoCo."""
    data, result, _ = sv.record("fresh_level_1.0", "level", 1.0, 1.0)
    assert not result.failed, result.failure
    path = tmp_path_factory.mktemp("fresh_vector") / "fresh_level_1.0.svec"
    path.write_bytes(data)
    return path, sv.info(data)


def _result(output: str, info: sv.VectorInfo):
    found = RESULT_RE.findall(output)
    assert len(found) == 1, f"expected one result line, got:\n{output}"
    name, out_bytes, crc, rec_bytes, rec_crc, verdict = found[0]
    assert name == info.name and int(rec_crc, 16) == info.output_crc and int(rec_bytes) == info.output_bytes
    return int(crc, 16), int(out_bytes), verdict


def _host(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(HOST_EXE), str(path)], stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=120)


def _qemu(path: Path, firmware_build: str) -> subprocess.CompletedProcess:
    if shutil.which("qemu-system-arm") is None:
        message = f"qemu-system-arm not found; to run this test: {APT_LINE}"
        if os.environ.get("CI"):
            pytest.fail(message + " (CI is set: not skipping)")
        pytest.skip(message)
    assert BOARD_ELF.is_file(), f"{BOARD_ELF} was not built (no arm-none-eabi-gcc with newlib?); {APT_LINE}\n" \
                                f"{firmware_build}"
    assert " " not in str(path), "the semihosting command line is split at its last space"
    return subprocess.run([str(ROOT / "scripts" / "run_qemu_test.sh"), "--timeout", "120", str(BOARD_ELF),
                           "-append", str(path)], cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True,
                          text=True, timeout=300)


def _assert_matches(proc: subprocess.CompletedProcess, info: sv.VectorInfo, where: str) -> None:
    crc, out_bytes, verdict = _result(proc.stdout, info)
    assert proc.returncode == 0 and verdict == "OK", (
        f"{where}: the servo over {info.name} computed CRC 0x{crc:08x} ({out_bytes} B), the sim's run "
        f"0x{info.output_crc:08x} ({info.output_bytes} B); exit {proc.returncode}. If the servo's sources "
        f"changed, regenerate the vectors: python -m lls_sim.board.servo_vectors record\n{proc.stdout}\n{proc.stderr}")
    assert crc == info.output_crc


def test_the_stored_vectors(vectors):
    """Four 20 s runs (0.6, 1.0, 1.4 m/s, the 10 deg climb), ramp-hold crank reset (no libm pow), small."""
    assert sorted(vectors) == NAMES
    for name, (_, info) in vectors.items():
        assert info.name == name
        assert info.periods == 20000 and info.duration == pytest.approx(19.999, abs=1e-6)
        assert info.stance_loads > 50 and info.swing_loads > 50      # the planner's plans at every step
        assert not info.flags & sv.FLAG_HERMITE, f"{name}: a hermite vector needs a tolerance on pow"
    stored = sum(path.stat().st_size for path in sv.stored_vectors(VECTOR_DIR))
    assert stored < 1_000_000, f"the stored vectors take {stored} B"


@pytest.mark.parametrize("name", NAMES)
def test_host_replay_is_the_sim_run(firmware_build, vectors, name):
    path, info = vectors[name]
    _assert_matches(_host(path), info, "host (glibc, -O2)")


@pytest.mark.parametrize("name", NAMES)
def test_qemu_cortex_m7_replay_is_the_sim_run(firmware_build, vectors, name):
    path, info = vectors[name]
    _assert_matches(_qemu(path, firmware_build), info, "QEMU mps2-an500 (Cortex-M7, newlib)")


def test_todays_sim_run_replays_on_the_host(firmware_build, fresh_vector):
    """A vector recorded now: the host library's replay (the servo as the sim calls it) writes the same
    vector, and the host program computes its CRC."""
    path, info = fresh_vector
    data = path.read_bytes()
    assert info.periods == 1000
    assert sv.replay(data) == data
    _assert_matches(_host(path), info, "host (glibc, -O2)")


def test_todays_sim_run_replays_on_the_board(firmware_build, fresh_vector):
    path, info = fresh_vector
    _assert_matches(_qemu(path, firmware_build), info, "QEMU mps2-an500 (Cortex-M7, newlib)")


def test_a_changed_input_is_found_and_placed(firmware_build, vectors, tmp_path):
    """The comparison has teeth: the last bit of period 1500's time flipped changes the CRC (the crank's
    reference runs on it), and the checkpoints place the first difference in periods 1000 to 1999."""
    path, info = vectors["level_1.0"]
    data = bytearray(path.read_bytes())
    periods = [pos for tag, pos in sv._records(bytes(data)) if tag == sv.TAG_PERIOD]
    data[periods[1500]] ^= 1                  # lls_servo_input.time's lowest byte
    changed = tmp_path / "changed.svec"
    changed.write_bytes(bytes(data))
    proc = _host(changed)
    assert proc.returncode == 1, proc.stdout
    assert _result(proc.stdout, info)[2] == "MISMATCH"
    assert "first difference in periods 1000 to 1999" in proc.stdout, proc.stdout


def test_the_recorder_does_not_change_the_run():
    """Recording (the sense from Python, the servo's offer wrapped) leaves the run as it is, bit for bit."""
    sv.check_recorder("level", 1.0, 0.5)


def test_stored_form_round_trips(vectors):
    """The stored form decodes to the plain vector, also where an angle is not count x resolution."""
    stored = (VECTOR_DIR / f"level_0.6{sv.SUFFIX}").read_bytes()
    resolution = sv.STORED_HEADER.unpack_from(lzma.decompress(stored))[2:6]
    data = bytearray(sv.replay(vectors["level_0.6"][0].read_bytes(), periods=300))
    first = next(pos for tag, pos in sv._records(bytes(data)) if tag == sv.TAG_PERIOD)
    struct.pack_into("<dd", data, first + 8, -0.0, 0.1)       # not a count x resolution: escapes
    data = bytes(data)
    assert sv.decode(sv.encode(data, resolution)) == data
    assert sv.decode(sv.encode(data)) == data
