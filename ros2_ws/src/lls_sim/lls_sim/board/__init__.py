"""The simulated boards: the board firmware run against the MuJoCo robot, on a pty or under QEMU.

Pure Python (no rclpy). ``docs/serial_protocol.md`` is the specification;
:mod:`lls_board.protocol` (messages) and :mod:`lls_board.framing` (COBS +
CRC-32), in the board's package, are what both ends speak. What the board
does is its C firmware's
(``lls_board/firmware``, for Python callers :class:`lls_board.board.BoardFirmware`);
:mod:`.emulator` runs it on a pty backed by MuJoCo and :mod:`.pil` runs its
ARM binary under QEMU. The host's end of the link (the session, the link
supervision, the board clock) is in :mod:`lls_sim.bridge`: nothing here
imports the host.
"""
