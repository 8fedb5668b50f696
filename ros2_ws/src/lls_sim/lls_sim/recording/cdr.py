"""The little CDR the recorder needs without decoding messages.

* :func:`leading_stamp_ns`: the ``header.stamp`` of a serialised message
  whose first field is a ``std_msgs/Header`` (or a ``builtin_interfaces/Time``,
  as ``rosgraph_msgs/Clock``), read from the raw bytes: that stamp is the
  first 8 bytes after the 4-byte encapsulation header (int32 sec, uint32
  nanosec; XCDR1, either byte order), so a message is never decoded for it.
* :class:`CdrWriter`: plain CDR (XCDR1, little endian) for the one message
  the recorder writes itself (``/tf``, :mod:`.tf`). Alignment is counted
  from the end of the encapsulation header, as the spec and Fast CDR do.
"""
from __future__ import annotations

import struct
from typing import Optional

ENCAPSULATION_HEADER = 4
# Representation identifiers (DDS-XTypes 7.6.3.1.2): plain CDR (XCDR1), big / little endian.
CDR_BE, CDR_LE = b'\x00\x00', b'\x00\x01'
STAMP_TYPES = ('std_msgs/Header', 'builtin_interfaces/Time')


def has_leading_stamp(msg_class) -> bool:
    """True if the message type's first field is a Header (or a Time): its stamp leads the CDR."""
    fields = msg_class.get_fields_and_field_types()
    return bool(fields) and next(iter(fields.values())) in STAMP_TYPES


def leading_stamp_ns(cdr: bytes) -> Optional[int]:
    """The leading stamp of ``cdr`` in nanoseconds; None if unset (0) or not readable."""
    if len(cdr) < ENCAPSULATION_HEADER + 8:
        return None
    representation = bytes(cdr[:2])
    if representation == CDR_LE:
        sec, nanosec = struct.unpack_from('<iI', cdr, ENCAPSULATION_HEADER)
    elif representation == CDR_BE:
        sec, nanosec = struct.unpack_from('>iI', cdr, ENCAPSULATION_HEADER)
    else:
        return None
    stamp = sec * 1_000_000_000 + nanosec
    return stamp if stamp > 0 else None


class CdrWriter:
    """Appends CDR primitives with their alignment; ``bytes()`` gives the serialised message."""

    def __init__(self):
        self._body = bytearray()

    def _align(self, size: int) -> None:
        self._body.extend(b'\x00' * (-len(self._body) % size))

    def uint32(self, value: int) -> 'CdrWriter':
        self._align(4)
        self._body.extend(struct.pack('<I', value))
        return self

    def int32(self, value: int) -> 'CdrWriter':
        self._align(4)
        self._body.extend(struct.pack('<i', value))
        return self

    def float64(self, value: float) -> 'CdrWriter':
        self._align(8)
        self._body.extend(struct.pack('<d', value))
        return self

    def string(self, value: str) -> 'CdrWriter':
        data = value.encode('utf-8') + b'\x00'
        self.uint32(len(data))
        self._body.extend(data)
        return self

    def __bytes__(self) -> bytes:
        return CDR_LE + b'\x00\x00' + bytes(self._body)
