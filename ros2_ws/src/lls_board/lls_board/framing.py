"""Frames on the wire: 0x00, COBS(body + CRC-32), 0x00.

The leading delimiter ends whatever line noise came before, so a frame sent
after garbage still decodes; an empty chunk between two delimiters is idle.

:func:`encode_frame` turns a message into wire bytes; :class:`FrameDecoder`
turns any byte stream back into packets. The decoder never raises: a frame
that is not valid is counted under its cause (``DecodeStats.bad``) and
dropped, and decoding resumes after the next 0x00 delimiter.

CRC-32 is CRC-32/ISO-HDLC (poly 0x04C11DB7 reflected, init and xorout
0xFFFFFFFF, check value 0xCBF43926 for b'123456789'), appended little-endian
over the whole body. It is computed with ``zlib.crc32`` (C) because the
``crc`` package's pure-Python tables cost ~85 us per frame, too much at
2 x 1 kHz; the tests check both give the same value.
"""
from __future__ import annotations

import struct
import zlib
from collections import Counter
from dataclasses import dataclass, field
from typing import List, Optional

from cobs import cobs

from lls_board.protocol import HEADER, PROTOCOL_VERSION, Message, Packet, pack_body, parse_body

DELIMITER = b'\x00'
CRC = struct.Struct('<I')
#: Longest encoded frame accepted (the longest body, CONFIG's, is 4 + 126 + 4 bytes, plus COBS overhead).
MAX_ENCODED = 160
#: Causes under which bad frames are counted.
CAUSES = ('cobs', 'short', 'crc', 'version', 'type', 'length', 'oversize')


def crc32(data: bytes) -> int:
    """CRC-32/ISO-HDLC of ``data``."""
    return zlib.crc32(data) & 0xFFFFFFFF


def frame_body(body: bytes) -> bytes:
    """Wire bytes of a raw body (header + payload): 0x00 + COBS(body + CRC) + 0x00."""
    return DELIMITER + cobs.encode(body + CRC.pack(crc32(body))) + DELIMITER


def encode_frame(message: Message, seq: int, version: int = PROTOCOL_VERSION) -> bytes:
    """Wire bytes of ``message`` with sequence number ``seq``."""
    return frame_body(pack_body(message, seq, version))


@dataclass
class DecodeStats:
    """What a decoder has seen: valid frames, bad frames by cause, bytes."""

    frames: int = 0
    bytes: int = 0
    bad: Counter = field(default_factory=Counter)
    last_bad_version: Optional[int] = None

    @property
    def bad_total(self) -> int:
        return sum(self.bad.values())


class FrameDecoder:
    """Streaming decoder: ``feed(bytes) -> [Packet, ...]``; never raises."""

    def __init__(self, max_encoded: int = MAX_ENCODED, version: int = PROTOCOL_VERSION):
        self.max_encoded = max_encoded
        self.version = version
        self.stats = DecodeStats()
        self._buffer = bytearray()
        self._discarding = False     # inside an over-long frame: skip to the next delimiter

    def feed(self, data: bytes) -> List[Packet]:
        """Decode what ``data`` completes; keep the unfinished tail for the next call."""
        self.stats.bytes += len(data)
        packets: List[Packet] = []
        if not data:
            return packets
        chunks = bytes(data).split(DELIMITER)
        tail = chunks.pop()
        for chunk in chunks:
            if self._discarding:
                self._discarding = False          # the over-long frame ends here
                continue
            if self._buffer:
                chunk = bytes(self._buffer) + chunk
                self._buffer.clear()
            packet = self._decode(chunk)
            if packet is not None:
                packets.append(packet)
        if not self._discarding:
            self._buffer += tail
            if len(self._buffer) > self.max_encoded:
                self.stats.bad['oversize'] += 1
                self._buffer.clear()
                self._discarding = True
        return packets

    def reset(self) -> None:
        """Drop a partial frame (e.g. after the port was reopened)."""
        self._buffer.clear()
        self._discarding = False

    def _decode(self, chunk: bytes) -> Optional[Packet]:
        if not chunk:
            return None                           # idle delimiter, not a frame
        if len(chunk) > self.max_encoded:
            return self._bad('oversize')
        try:
            raw = cobs.decode(chunk)
        except cobs.DecodeError:
            return self._bad('cobs')
        if len(raw) < HEADER.size + CRC.size:
            return self._bad('short')
        body, (crc_value,) = raw[:-CRC.size], CRC.unpack(raw[-CRC.size:])
        if crc32(body) != crc_value:
            return self._bad('crc')
        result = parse_body(body, self.version)
        if result.packet is None:
            if result.cause == 'version':
                self.stats.last_bad_version = result.version
            return self._bad(result.cause)
        self.stats.frames += 1
        return result.packet

    def _bad(self, cause: str) -> None:
        self.stats.bad[cause] += 1
        return None
