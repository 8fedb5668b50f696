"""The emulator's end of a pseudo-terminal pair: the host opens the slave like a serial port.

:class:`PtyPort` creates the pair with ``os.openpty()`` (raw mode, so the
line discipline neither echoes nor translates bytes), optionally exposes the
slave under a stable symlink (``--link /tmp/lls_board``), and can be closed
and reopened to emulate an unplug / replug: closing both ends makes the
host's reads fail (as a USB adapter that disappears), and the symlink is
removed until the new pair exists.
"""
from __future__ import annotations

import errno
import os
import tty
from typing import Optional


def open_host_end(path: str) -> int:
    """Open the slave end (``path``) as a host opens a serial port: raw, non-blocking; the descriptor."""
    fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    tty.setraw(fd)
    return fd


def read_available(fd: int) -> bytes:
    """Every byte that can be read from a non-blocking descriptor now (b'' if none, or at its end)."""
    out = b''
    while True:
        try:
            chunk = os.read(fd, 65536)
        except BlockingIOError:
            return out
        if not chunk:
            return out
        out += chunk


class PtyPort:
    """Non-blocking master side of a pty pair, with an optional symlink to the slave."""

    def __init__(self, link: Optional[str] = None):
        self.link = link
        self.master: Optional[int] = None
        self.slave: Optional[int] = None
        self.slave_path = ''
        self.bytes_dropped = 0

    @property
    def path(self) -> str:
        """What the host opens: the symlink if there is one, else the slave device."""
        return self.link or self.slave_path

    def open(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        tty.setraw(self.master)
        os.set_blocking(self.master, False)
        self.slave_path = os.ttyname(self.slave)
        if self.link:
            tmp = f'{self.link}.tmp{os.getpid()}'
            if os.path.lexists(tmp):
                os.unlink(tmp)
            os.symlink(self.slave_path, tmp)
            os.replace(tmp, self.link)

    def close(self) -> None:
        """Remove the symlink and close both ends (the host sees the device vanish)."""
        if self.link and os.path.islink(self.link):
            os.unlink(self.link)
        for fd in (self.master, self.slave):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self.master = self.slave = None

    @property
    def is_open(self) -> bool:
        return self.master is not None

    def read(self, limit: int = 65536) -> bytes:
        """Whatever the host has written (b'' if nothing or closed)."""
        if self.master is None:
            return b''
        try:
            return os.read(self.master, limit)
        except BlockingIOError:
            return b''
        except OSError as err:
            if err.errno == errno.EIO:
                return b''
            raise

    def write(self, data: bytes) -> None:
        """Send ``data``; what does not fit in the pty buffer (host not reading) is dropped."""
        if self.master is None or not data:
            return
        try:
            sent = os.write(self.master, data)
        except (BlockingIOError, OSError):
            sent = 0
        self.bytes_dropped += len(data) - sent
