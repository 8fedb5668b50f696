"""The LLS runner's motor board: the C firmware's host build and its thin Python binding.

``firmware/`` holds the board's one source (C11): the 1 kHz leg servo, plan
validation, the serial protocol and the board's state machine; it is built for
this host (``liblls_firmware.so``, by colcon) and for the Cortex-M7
(``scripts/build_firmware.sh``). :mod:`lls_board.leg_servo` is the servo for
Python callers (the simulated board, the emulator, the standalone loop);
:mod:`lls_board.board` is the whole board (its state machine: host frames in,
the 1 kHz period, frames out) for them.
"""
