"""The motor board's side of the link: the serial protocol, its framing, and the boards that run it.

Pure Python (no rclpy). ``docs/serial_protocol.md`` is the specification;
:mod:`.protocol` (messages) and :mod:`.framing` (COBS + CRC-32) are what
both ends speak. What the board does is its C firmware's
(``lls_board/firmware``, for Python callers :class:`lls_board.board.BoardFirmware`);
:mod:`.emulator` runs it on a pty backed by MuJoCo and :mod:`.pil` runs its
ARM binary under QEMU. The host's end of the link (the session, the link
supervision, the board clock) is in :mod:`lls_sim.bridge`: nothing here
imports the host.
"""
