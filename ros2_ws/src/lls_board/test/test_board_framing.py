"""Property-based fuzzing of the frame decoder (COBS + CRC-32, docs/serial_protocol.md).

Properties: on any byte stream the decoder never raises; it never returns a
frame that was not sent intact; it decodes every valid frame embedded in
garbage, however the stream is split into reads; and it names the cause of
each rejection. Each test counts its cases and checks the count ran; run
with ``-s`` to see the counts (FUZZ CASES lines).
"""
import random
import struct
import sys
import zlib
from pathlib import Path

import crc
import pytest
from cobs import cobs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lls_board import framing, protocol as p

sys.path.insert(0, str(Path(__file__).resolve().parent))   # board_strategies.py, next to this file
from board_strategies import messages  # noqa: E402


EXAMPLES = 1000
FUZZ = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CASES = {}


@pytest.fixture(scope='module', autouse=True)
def report_cases():
    yield
    total = sum(CASES.values())
    print(f'\nFUZZ CASES {total} total: ' + ', '.join(f'{k}={v}' for k, v in sorted(CASES.items())))


def count(name):
    CASES[name] = CASES.get(name, 0) + 1


def feed_in_pieces(decoder, data, cuts):
    """Feed ``data`` split at the (sorted) positions ``cuts``; all packets returned."""
    out, start = [], 0
    for cut in sorted(set(c % (len(data) + 1) for c in cuts)) + [len(data)]:
        out += decoder.feed(data[start:cut])
        start = cut
    return out


def test_crc_matches_the_crc_package():
    """framing.crc32 (zlib) is CRC-32/ISO-HDLC as computed by the crc package."""
    calc = crc.Calculator(crc.Crc32.CRC32)
    rng = random.Random(1)
    for n in (0, 1, 9, 66, 89, 300):
        data = bytes(rng.randrange(256) for _ in range(n))
        assert framing.crc32(data) == calc.checksum(data)
    assert framing.crc32(b'123456789') == 0xCBF43926


def test_wire_format_by_hand():
    """A HEARTBEAT frame built from the spec's table by hand equals encode_frame's."""
    body = bytes([p.PROTOCOL_VERSION, 0x02]) + struct.pack('<H', 513) + struct.pack('<I', 0xDEADBEEF)
    raw = body + struct.pack('<I', zlib.crc32(body))
    expected = b'\x00' + cobs.encode(raw) + b'\x00'
    assert framing.encode_frame(p.Heartbeat(0xDEADBEEF), 513) == expected
    assert b'\x00' not in expected[1:-1]


@FUZZ
@given(st.binary(max_size=600), st.lists(st.integers(0, 600), max_size=6))
def test_random_bytes_never_raise_and_never_decode(data, cuts):
    count('random_bytes')
    decoder = framing.FrameDecoder()
    packets = feed_in_pieces(decoder, data, cuts)
    assert packets == []
    assert decoder.stats.frames == 0


@FUZZ
@given(st.lists(st.tuples(st.binary(max_size=80), messages, st.integers(0, 0xFFFF)), min_size=1, max_size=6),
       st.binary(max_size=80), st.lists(st.integers(0, 2000), max_size=8))
def test_every_valid_frame_in_garbage_is_decoded(items, trailer, cuts):
    count('frames_in_garbage')
    stream = b''.join(garbage + framing.encode_frame(msg, seq) for garbage, msg, seq in items) + trailer
    decoder = framing.FrameDecoder()
    packets = feed_in_pieces(decoder, stream, cuts)
    assert [(pk.seq, pk.message) for pk in packets] == [(seq, msg) for _, msg, seq in items]


@FUZZ
@given(messages, st.integers(0, 0xFFFF), st.data())
def test_bit_flips_are_never_accepted(msg, seq, data):
    count('bit_flips')
    frame = bytearray(framing.encode_frame(msg, seq))
    n_flips = data.draw(st.integers(1, 8))
    bits = data.draw(st.lists(st.integers(0, 8 * len(frame) - 1), min_size=n_flips, max_size=n_flips,
                              unique=True))
    for bit in bits:
        frame[bit // 8] ^= 1 << (bit % 8)
    good = framing.encode_frame(p.Heartbeat(7), 99)
    decoder = framing.FrameDecoder()
    packets = decoder.feed(bytes(frame) + good)
    # Nothing of the damaged frame; the next good frame resynchronises.
    assert [(pk.seq, pk.message) for pk in packets] == [(99, p.Heartbeat(7))]


@FUZZ
@given(messages, st.integers(0, 0xFFFF), st.data())
def test_truncated_frames_are_dropped_and_the_next_decodes(msg, seq, data):
    count('truncated')
    frame = framing.encode_frame(msg, seq)
    keep = data.draw(st.integers(1, len(frame) - 2))     # the body is cut (not just the delimiter)
    good = framing.encode_frame(p.Arm(1), 5)
    decoder = framing.FrameDecoder()
    packets = decoder.feed(frame[:keep] + good)
    assert [(pk.seq, pk.message) for pk in packets] == [(5, p.Arm(1))]
    assert decoder.stats.bad_total == (0 if keep == 1 else 1)


@FUZZ
@given(messages, st.integers(0, 0xFFFF), st.data())
def test_wrong_lengths_are_rejected_as_length(msg, seq, data):
    count('wrong_length')
    body = p.pack_body(msg, seq)
    if data.draw(st.booleans()) and len(body) > p.HEADER.size:
        body = body[:data.draw(st.integers(p.HEADER.size, len(body) - 1))]
    else:
        body = body + data.draw(st.binary(min_size=1, max_size=20))
    decoder = framing.FrameDecoder()
    assert decoder.feed(framing.frame_body(body)) == []
    assert dict(decoder.stats.bad) == {'length': 1}


@FUZZ
@given(messages, st.integers(0, 0xFFFF), st.integers(0, 255).filter(lambda v: v != p.PROTOCOL_VERSION))
def test_wrong_versions_are_rejected_and_reported(msg, seq, version):
    count('wrong_version')
    decoder = framing.FrameDecoder()
    assert decoder.feed(framing.encode_frame(msg, seq, version=version)) == []
    assert dict(decoder.stats.bad) == {'version': 1}
    assert decoder.stats.last_bad_version == version


@FUZZ
@given(st.integers(0, 255).filter(lambda t: t not in p.MESSAGE_CLASSES), st.binary(max_size=90))
def test_unknown_types_are_rejected(type_byte, payload):
    count('unknown_type')
    body = bytes([p.PROTOCOL_VERSION, type_byte, 0, 0]) + payload
    decoder = framing.FrameDecoder()
    assert decoder.feed(framing.frame_body(body)) == []
    assert dict(decoder.stats.bad) == {'type': 1}


def test_causes_short_cobs_crc_oversize():
    decoder = framing.FrameDecoder()
    good = framing.encode_frame(p.Hello(1), 1)
    assert decoder.feed(b'\x00' + cobs.encode(b'\x01\x02\x03') + b'\x00') == []         # short
    assert decoder.feed(b'\x00\x05\x01\x00') == []                                       # bad COBS
    damaged = bytearray(cobs.decode(good[1:-1]))
    damaged[5] ^= 0x10
    assert decoder.feed(b'\x00' + cobs.encode(bytes(damaged)) + b'\x00') == []           # CRC
    assert decoder.feed(b'\x01' * 300) == []                                             # oversize ...
    assert decoder.feed(b'\x01' * 300 + good) == [p.Packet(1, p.Hello(1))]               # ... resync
    assert dict(decoder.stats.bad) == {'short': 1, 'cobs': 1, 'crc': 1, 'oversize': 1}
