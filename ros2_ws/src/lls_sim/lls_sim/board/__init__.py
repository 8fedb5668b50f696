"""The motor board: serial protocol, framing, link supervision, firmware and emulator.

Pure Python (no rclpy). ``docs/serial_protocol.md`` is the specification;
:mod:`.protocol` (messages), :mod:`.framing` (COBS + CRC-32) and
:mod:`.link` (supervision) are the host side's core, :mod:`.board_firmware`
is what the board does, :mod:`.emulator` runs it on a pty backed by MuJoCo.
"""
