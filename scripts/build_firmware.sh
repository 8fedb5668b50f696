#!/usr/bin/env bash
# Build the motor board's firmware, host and board, idempotently (a second run
# with nothing changed is a no-op build):
#   1. host: the portable core as liblls_firmware.so (ros2_ws/src/lls_board/firmware,
#      the same CMakeLists colcon uses)                -> ros2_ws/build_firmware/host
#      and the test programs of firmware/test/qemu as host executables, with the
#      QEMU instruction-count plugin (libinsn_count_plugin.so) -> ros2_ws/build_firmware/host_tests
#   2. board (needs arm-none-eabi-gcc + newlib): the firmware ELFs for QEMU's
#      mps2-an500 (Cortex-M7: lls_mps2_an500.elf, and lls_mps2_an500_pil.elf for the
#      processor in the loop, scripts/board_pil.py) and the QEMU test ELFs
#                                                      -> ros2_ws/build_firmware/mps2_an500
#      then prints each firmware's flash and RAM use against the board's budget
#      (64 KiB / 16 KiB; the link itself fails past it).
# Without the cross compiler only the host part is built and the apt line to run
# is printed; that is a failure only with --require-arm.
# Run a QEMU test ELF with scripts/run_qemu_test.sh FILE.elf.
#
# Usage: scripts/build_firmware.sh [--require-arm] [--clean] [-v]
#   --require-arm  exit non-zero when the board part cannot be built
#   --clean        wipe ros2_ws/build_firmware first
#   -v             show the CMake and compiler output (else in build_firmware/build.log)
# Environment: LLS_BUILD_JOBS (default 2) parallel compile jobs.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FW="$ROOT/ros2_ws/src/lls_board/firmware"
OUT="$ROOT/ros2_ws/build_firmware"
LOG="$OUT/build.log"
JOBS="${LLS_BUILD_JOBS:-2}"
APT_LINE="apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm"
FLASH_BUDGET=65536
RAM_BUDGET=16384

require_arm=0
verbose=0
for arg in "$@"; do
    case "$arg" in
        --require-arm) require_arm=1 ;;
        --clean) rm -rf "$OUT" ;;
        -v) verbose=1 ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) echo "build_firmware.sh: unknown argument '$arg' (see --help)" >&2; exit 2 ;;
    esac
done

mkdir -p "$OUT"
# colcon (scripts/setup.sh, run in ros2_ws) must not look for packages in here.
[ -e "$OUT/COLCON_IGNORE" ] || : > "$OUT/COLCON_IGNORE"
: > "$LOG"
command -v cmake >/dev/null || { echo "build_firmware.sh: cmake not found (apt-get install -y cmake)" >&2; exit 1; }

# Run a command, its output to the log (or the terminal with -v); on failure
# show the log's tail and stop.
run() {
    if [ $verbose = 1 ]; then
        "$@" 2>&1 | tee -a "$LOG"
        return "${PIPESTATUS[0]}"
    fi
    if ! "$@" >> "$LOG" 2>&1; then
        tail -n 40 "$LOG" >&2
        echo "build_firmware.sh: failed: $* (full log: ${LOG#"$ROOT"/})" >&2
        exit 1
    fi
}

# configure SRC BUILD [cmake args...]: only when the tree has no cache yet
# (afterwards `cmake --build` re-runs CMake by itself when a CMakeLists changes).
configure() {
    local src="$1" bld="$2"
    shift 2
    if [ ! -f "$bld/CMakeCache.txt" ]; then
        local gen=()
        command -v ninja >/dev/null && gen=(-G Ninja)
        run cmake -S "$src" -B "$bld" "${gen[@]}" "$@"
    fi
}

# ------------------------------------------------------------------ 1. host
echo "==> firmware: host library and host tests (ros2_ws/build_firmware/host, host_tests)"
# -O2, as on the board (cmake/arm-none-eabi.cmake); asserts stay on.
configure "$FW" "$OUT/host" -DCMAKE_C_FLAGS=-O2
run cmake --build "$OUT/host" --parallel "$JOBS"
configure "$FW/test/qemu" "$OUT/host_tests" -DCMAKE_C_FLAGS=-O2
run cmake --build "$OUT/host_tests" --parallel "$JOBS"

# ----------------------------------------------------------------- 2. board
have_arm=0
if command -v arm-none-eabi-gcc >/dev/null; then
    # newlib (libnewlib-arm-none-eabi) brings the specs files the links use.
    case "$(arm-none-eabi-gcc -print-file-name=rdimon.specs)" in
        */*) have_arm=1 ;;
    esac
fi
if [ $have_arm = 0 ]; then
    echo "    arm-none-eabi-gcc with newlib not found: built the host part only. To build the board, run (as root):"
    echo "$APT_LINE"
    [ $require_arm = 1 ] && exit 1
    exit 0
fi

echo "==> firmware: board, mps2-an500 Cortex-M7 (ros2_ws/build_firmware/mps2_an500)"
configure "$FW/port/mps2_an500" "$OUT/mps2_an500" \
    -DCMAKE_TOOLCHAIN_FILE="$FW/cmake/arm-none-eabi.cmake" -DCMAKE_BUILD_TYPE=Release
run cmake --build "$OUT/mps2_an500" --parallel "$JOBS"

# The plain port (SysTick ticks) and the processor-in-the-loop build (the plant's frames are the tick:
# scripts/board_pil.py runs it), each with the board linked in.
for ELF in "$OUT/mps2_an500/lls_mps2_an500.elf" "$OUT/mps2_an500/lls_mps2_an500_pil.elf"; do
    echo "    ${ELF#"$ROOT"/}"
    arm-none-eabi-size "$ELF" | sed 's/^/    /'
    arm-none-eabi-size "$ELF" | awk -v fb=$FLASH_BUDGET -v rb=$RAM_BUDGET -v stack="$(arm-none-eabi-size -A "$ELF" | awk '$1 == ".stack" {print $2}')" '
        NR == 2 {
            flash = $1 + $2; ram = $2 + $3
            printf "    flash (text + data):        %6d B of %d B (64 KiB) = %5.1f %%\n", flash, fb, 100 * flash / fb
            printf "    RAM   (data + bss + stack): %6d B of %d B (16 KiB) = %5.1f %%  (stack %d B)\n", ram, rb, 100 * ram / rb, stack
        }'
done
for t in "$OUT"/mps2_an500/qemu_tests/*.elf; do
    [ -e "$t" ] && echo "    QEMU test: ${t#"$ROOT"/}   (run: scripts/run_qemu_test.sh ${t#"$ROOT"/})"
done
plugin="$OUT/host_tests/libinsn_count_plugin.so"
[ -e "$plugin" ] && echo "    QEMU instruction-count plugin: ${plugin#"$ROOT"/}   (benchmarks/bench_firmware.py)"
command -v qemu-system-arm >/dev/null || { echo "    qemu-system-arm not found: to run the QEMU tests, run (as root):"; echo "$APT_LINE"; }
exit 0
