#!/usr/bin/env python3
"""The motor board emulator on a pty (lls_sim.board.emulator_cli); run after `source scripts/env.sh`.

    scripts/board_emulator.py --link /tmp/lls_board [--truth-log truth.csv] [fault options]
    scripts/run_stack.sh --backend serial --port /tmp/lls_board

Same as `ros2 run lls_sim board_emulator ...`; --help lists the fault injection options.
"""
import sys

from lls_sim.board.emulator_cli import main

if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
