#!/usr/bin/env python3
"""The board's firmware binary under QEMU as the board, the MuJoCo robot as its plant (lls_sim.board.pil_cli);
run after `source scripts/env.sh` and scripts/build_firmware.sh.

    scripts/board_pil.py --link /tmp/lls_board [--time-scale 1.0] [--truth-log truth.csv]
    scripts/run_stack.sh --backend serial --port /tmp/lls_board

Same as `ros2 run lls_sim board_pil ...`; --help lists the options.
"""
import sys

from lls_sim.board.pil_cli import main

if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
