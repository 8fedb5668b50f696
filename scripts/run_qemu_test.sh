#!/usr/bin/env bash
# Run one firmware test ELF (ros2_ws/build_firmware/mps2_an500/qemu_tests/*.elf,
# built by scripts/build_firmware.sh) on QEMU's mps2-an500 (Cortex-M7):
#   qemu-system-arm -machine mps2-an500 -nographic -semihosting -kernel FILE.elf
# The test's printf goes through semihosting to stdout, UART0 (the host link)
# to stdout too (-nographic), a fault's message to stderr.
#
# Exit status: the test's own (main's return value or exit(n): QEMU passes it on
# through semihosting SYS_EXIT_EXTENDED), 1 after a fault (the test start-up's
# fault handler exits QEMU with ADP_Stopped_RunTimeErrorUnknown), 124 when the
# timeout killed QEMU (a hung test, or an ELF that never exits, e.g. the firmware).
#
# Usage: scripts/run_qemu_test.sh [--timeout SECONDS] [--icount] FILE.elf [extra qemu args...]
#   --timeout S  kill QEMU after S seconds of wall time (default 60)
#   --icount     add "-icount shift=0,sleep=off": the virtual clock is the
#                instruction count (2^0 ns per instruction, a 1 GHz virtual CPU),
#                so SysTick and every timer fire at the same instruction on every
#                run (deterministic, independent of the host's load), and an idle
#                CPU (WFI) jumps straight to its next timer deadline instead of
#                waiting in real time. Without it QEMU's virtual time follows the
#                host's clock: timing then varies run to run.
set -euo pipefail

timeout_s=60
icount=()
while [ $# -gt 0 ]; do
    case "$1" in
        --timeout) timeout_s="$2"; shift 2 ;;
        --icount) icount=(-icount shift=0,sleep=off); shift ;;
        -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
        *) break ;;
    esac
done
[ $# -ge 1 ] || { echo "usage: scripts/run_qemu_test.sh [--timeout S] [--icount] FILE.elf [qemu args...]" >&2; exit 2; }
elf="$1"
shift
[ -f "$elf" ] || { echo "run_qemu_test.sh: no such file: $elf (build it: scripts/build_firmware.sh)" >&2; exit 2; }
command -v qemu-system-arm >/dev/null || {
    echo "run_qemu_test.sh: qemu-system-arm not found; run (as root):" >&2
    echo "apt-get install -y gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm" >&2
    exit 2
}

exec timeout -k 5 "$timeout_s" qemu-system-arm -machine mps2-an500 -nographic -semihosting \
    "${icount[@]}" -kernel "$elf" "$@"
