"""The motor board's host side: serial protocol, framing, link supervision, and the board emulator.

Pure Python (no rclpy). ``docs/serial_protocol.md`` is the specification;
:mod:`.protocol` (messages), :mod:`.framing` (COBS + CRC-32) and
:mod:`.link` (supervision) are the host side's core. What the board does is
its C firmware's (``lls_board/firmware``, for Python callers
:class:`lls_board.board.BoardFirmware`); :mod:`.emulator` runs it on a pty
backed by MuJoCo.
"""
