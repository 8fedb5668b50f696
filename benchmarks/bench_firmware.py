"""The board's leg servo on the Cortex-M7: instructions per 1 kHz period, against a bar of 20,000.

    source scripts/env.sh && python benchmarks/bench_firmware.py [--smoke] [--vector NAME ...]

Builds the firmware (scripts/build_firmware.sh --require-arm: it prints the firmware's flash and RAM
against the board's 64 KiB / 16 KiB) and runs the servo's replay program
(firmware/test/qemu/test_servo_vectors.elf) over the stored test vectors
(firmware/test/vectors: 20 s of the MuJoCo loop at 0.6, 1.0, 1.4 m/s and up the 10 deg
climb) on QEMU's mps2-an500, with the instruction-count plugin
(firmware/test/qemu/insn_count_plugin.c, built with the host tests) counting the guest
instructions of every call. QEMU does not model the Cortex-M7's DWT cycle counter (it
reads as zero), so the figure is instructions, exact to the instruction, not cycles: the
M7 issues up to two per cycle, and its cache and FPU latencies are not modelled.

Per vector it prints the servo's period (lls_servo_sense + lls_servo_command, both legs;
the markers' own two instructions taken off) as mean and max instructions, the max as a
fraction of a 400 MHz core's 1 ms (400,000 instructions at one a cycle), the plan loads
(lls_servo_load_stance / _swing) and the worst period with its loads; the replay's CRC
must be the recorded one (the board computed what the sim ran). Exit status 1 when a
replay differs or a period's max passes the bar.

--smoke: the first 2000 periods of level_1.0 only (the vector cut by the host library's
replay, lls_sim.board.servo_vectors.replay), for a quick check that the pipeline works.
"""
from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

from lls_sim.board import servo_vectors as sv

REPO = Path(__file__).resolve().parent.parent
BUILD = REPO / "ros2_ws" / "build_firmware"
ELF = BUILD / "mps2_an500" / "qemu_tests" / "test_servo_vectors.elf"
PLUGIN = BUILD / "host_tests" / "libinsn_count_plugin.so"
CORE_OBJECTS = BUILD / "mps2_an500" / "core" / "CMakeFiles" / "lls_firmware_core.dir" / "src"
WORK = BUILD / "bench_firmware"
CORE_HZ = 400e6
PERIOD_S = 1e-3
BAR = 20_000
RESULT_RE = re.compile(r"^servo_vectors (\S+): output (\d+) B crc 0x([0-9a-f]{8}) recorded (\d+) B crc "
                       r"0x([0-9a-f]{8}) (OK|MISMATCH)$", re.MULTILINE)


def build() -> str:
    proc = subprocess.run([str(REPO / "scripts" / "build_firmware.sh"), "--require-arm"], cwd=REPO,
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=1800)
    if proc.returncode != 0:
        raise SystemExit(f"build_firmware.sh failed:\n{proc.stdout}\n{proc.stderr}")
    return proc.stdout


def servo_code_size() -> str:
    """The code and data of servo.c and plan.c on the board (every function, used or not)."""
    objects = [CORE_OBJECTS / "servo.c.obj", CORE_OBJECTS / "plan.c.obj"]
    proc = subprocess.run(["arm-none-eabi-size", *map(str, objects)], capture_output=True, text=True, check=True)
    text = sum(int(line.split()[0]) + int(line.split()[1]) for line in proc.stdout.splitlines()[1:])
    return f"servo.c + plan.c on the board: {text} B of flash (text + rodata + data, all functions)"


def counts(vector: Path, log: Path) -> tuple:
    """(the replay's stdout, the plugin's windows [(name, instructions)]) of one vector under QEMU."""
    proc = subprocess.run([str(REPO / "scripts" / "run_qemu_test.sh"), "--timeout", "300", str(ELF), "-append",
                           str(vector), "-plugin", f"{PLUGIN},out={log}"], cwd=REPO, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=600)
    found = RESULT_RE.findall(proc.stdout)
    if proc.returncode != 0 or len(found) != 1 or found[0][5] != "OK":
        raise SystemExit(f"the replay of {vector} under QEMU failed (exit {proc.returncode}):\n{proc.stdout}\n"
                         f"{proc.stderr}")
    windows = [(name, int(n)) for name, n in (line.split() for line in log.read_text().splitlines())]
    return proc.stdout, windows


def periods(windows: list) -> dict:
    """Per period (sense, its loads, command) from the plugin's windows, the markers' cost taken off."""
    if not windows or windows[0][0] != "calibrate":
        raise ValueError("the plugin's first window is not the calibration")
    overhead = windows[0][1]
    servo, loads, with_loads = [], [], []
    sense = None
    period_loads = []
    for name, n in windows[1:]:
        n -= overhead
        if name == "sense":
            sense, period_loads = n, []
        elif name == "load":
            loads.append(n)
            period_loads.append(n)
        elif name == "command":
            servo.append(sense + n)
            with_loads.append(sense + n + sum(period_loads))
    return {"overhead": overhead, "servo": servo, "loads": loads, "with_loads": with_loads}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--smoke", action="store_true", help="2000 periods of level_1.0 only")
    ap.add_argument("--vector", nargs="+", choices=sorted(sv.VECTORS), help="these stored vectors only")
    args = ap.parse_args()
    report = build()
    elf = "lls_mps2_an500.elf"
    for line in report.splitlines():
        if line.strip().endswith(".elf") and "QEMU test" not in line:
            elf = line.strip().rsplit("/", 1)[-1]          # build_firmware.sh names each ELF before its sizes
        elif "flash" in line or "RAM" in line:
            print(f"firmware ELF ({elf}) {line.strip()}")
    print(servo_code_size())
    WORK.mkdir(parents=True, exist_ok=True)
    names = ["level_1.0"] if args.smoke else (args.vector or sorted(sv.VECTORS))
    worst, failed = 0, False
    for name in names:
        data = sv.read(sv.source_dir() / f"{name}{sv.SUFFIX}")
        if args.smoke:
            data = sv.replay(data, periods=2000, name=f"{name}_2000")
        vector = WORK / f"{name}{'_smoke' if args.smoke else ''}.svec"
        vector.write_bytes(data)
        start = time.perf_counter()
        stdout, windows = counts(vector, WORK / f"{vector.stem}.insn")
        wall = time.perf_counter() - start
        p = periods(windows)
        servo, loads, with_loads = p["servo"], p["loads"], p["with_loads"]
        peak = max(servo)
        worst = max(worst, peak)
        failed |= peak > BAR
        state = re.search(r"lls_servo (\d+) B", stdout)
        print(f"{name}: {len(servo)} periods ({len(servo) * PERIOD_S:.0f} s), replay CRC == recorded (QEMU "
              f"{wall:.2f} s wall){'' if state is None else f', servo state {state.group(1)} B of RAM'}")
        print(f"  servo period (sense + command, both legs): mean {statistics.fmean(servo):.0f}, max {peak} "
              f"instructions = {100 * peak / (CORE_HZ * PERIOD_S):.3f} % of a 400 MHz core's 1 ms "
              f"({CORE_HZ * PERIOD_S:,.0f}); bar {BAR:,}: {'PASS' if peak <= BAR else 'FAIL'}")
        if loads:
            print(f"  plan loads: {len(loads)}, mean {statistics.fmean(loads):.0f}, max {max(loads)} instructions; "
                  f"worst period with its loads {max(with_loads)}")
    print(f"worst servo period over {len(names)} vector(s): {worst} instructions "
          f"({100 * worst / (CORE_HZ * PERIOD_S):.3f} % of 1 ms at 400 MHz), bar {BAR:,}: "
          f"{'FAIL' if failed else 'PASS'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
