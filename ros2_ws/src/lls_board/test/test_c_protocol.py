"""The firmware's protocol v4 codec in C (firmware/src/crc32.c, cobs.c, protocol.c, framing.c) against the
Python reference (lls_board.protocol, lls_board.framing, the `cobs` package, zlib) and against
facts that come from neither: the CRC-32/ISO-HDLC check value, published COBS vectors and the byte
offsets of docs/serial_protocol.md's tables.

The library is $LLS_FIRMWARE_LIB, else built here with cmake into a temporary directory.
"""
import ctypes
import math
import os
import random
import struct
import subprocess
import sys
import zlib
from ctypes import (POINTER, Structure, Union, byref, c_double, c_float, c_int, c_int32, c_int64, c_size_t,
                    c_uint8, c_uint16, c_uint32, c_uint64, c_void_p)
from dataclasses import fields
from pathlib import Path

import pytest
from cobs import cobs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lls_control.contact_events import DebounceParams
from lls_control.crank_servo import CrankGains
from lls_control.leg_plans import StancePlan, SwingPlan
from lls_control.leg_servo import ServoConfig
from lls_control.hip_servo import SwingGains
from lls_board import framing, protocol as p

FIRMWARE = Path(__file__).resolve().parents[1] / 'firmware'
sys.path.insert(0, str(Path(__file__).resolve().parent))   # board_strategies.py, next to this file
from board_strategies import messages  # noqa: E402

PROPERTY = settings(max_examples=300, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
NM = 4

# ---------------------------------------------------------------- the C structs (include/lls_fw/*.h)


class MotorConfig(Structure):
    _fields_ = [('counts_per_rev', c_uint32), ('gear_ratio', c_float), ('current_limit', c_float),
                ('torque_gain', c_float)]


class CrankTiming(Structure):
    _fields_ = [('min_reset_time', c_double), ('reset_profile', c_uint8), ('adapt_stance_time', c_uint8),
                ('stance_time_weight', c_double)]


class SwingTiming(Structure):
    _fields_ = [('min_recirculation_time', c_double), ('adapt_stance_time', c_uint8),
                ('stance_time_weight', c_double)]


class CServoConfig(Structure):
    _fields_ = [('l0', c_double), ('l_dev', c_double), ('step_period', c_double), ('crank', CrankTiming),
                ('swing', SwingTiming), ('debounce_samples', c_uint32)]


class HelloMsg(Structure):
    _fields_ = [('host_time_us', c_uint32)]


class ArmMsg(Structure):
    _fields_ = [('action', c_uint8)]


class ConfigMsg(Structure):
    _fields_ = [('watchdog_ms', c_uint16), ('state_decimation', c_uint16), ('motors', MotorConfig * NM),
                ('servo', CServoConfig)]


class ImpedanceMsg(Structure):
    _fields_ = [('mask', c_uint8), ('sample_time_us', c_uint32)] + [
        (name, c_float * NM) for name in ('position', 'velocity', 'effort', 'kp', 'kd')]


class CurrentMsg(Structure):
    _fields_ = [('mask', c_uint8), ('current', c_float * NM)]


class CStancePlan(Structure):
    _fields_ = [('side', c_uint8), ('step_index', c_int64)] + [
        (name, c_double) for name in ('omega', 'crank_phase_td', 'kp', 'kd', 'reset_fraction', 'yaw_kp',
                                      'yaw_kd', 'yaw_td', 'yaw_rate_td', 'stance_time', 'course')]


class CSwingPlan(Structure):
    _fields_ = [('side', c_uint8), ('step_index', c_int64)] + [
        (name, c_double) for name in ('hip_target', 'kp', 'kd', 'inertia_feedforward', 'recirculation_fraction')]


class StateMsg(Structure):
    _fields_ = [('board_time_us', c_uint64), ('last_command_seq', c_uint16), ('last_rx_seq', c_uint16),
                ('faults', c_uint16), ('status', c_uint8), ('contacts', c_uint8), ('rx_bad_frames', c_uint16),
                ('counts', c_int32 * NM), ('rate', c_float * NM), ('current', c_float * NM),
                ('step_index', c_uint32), ('plans_loaded', c_uint16), ('plans_rejected', c_uint16),
                ('plans_late', c_uint16), ('yaw_rate', c_float)]


class BoardInfoMsg(Structure):
    _fields_ = [('firmware_version', c_uint16), ('motor_count', c_uint8), ('board_id', c_uint8),
                ('watchdog_ms', c_uint16), ('boot_count', c_uint32)]


class ContactEventMsg(Structure):
    _fields_ = [('board_time_us', c_uint64), ('leg', c_uint8), ('kind', c_uint8), ('hip_angle', c_double),
                ('crank_angle', c_double), ('yaw', c_double), ('step_index', c_uint32)]


class PlanAckMsg(Structure):
    _fields_ = [('seq', c_uint16), ('kind', c_uint8), ('leg', c_uint8), ('step_index', c_uint32),
                ('result', c_uint8)]


class MessageUnion(Union):
    _fields_ = [('hello', HelloMsg), ('heartbeat', HelloMsg), ('arm', ArmMsg), ('config', ConfigMsg),
                ('impedance', ImpedanceMsg), ('current', CurrentMsg), ('stance_plan', CStancePlan),
                ('swing_plan', CSwingPlan), ('state', StateMsg), ('board_info', BoardInfoMsg),
                ('contact_event', ContactEventMsg), ('plan_ack', PlanAckMsg)]


class Message(Structure):
    _anonymous_ = ('u',)
    _fields_ = [('type', c_uint8), ('u', MessageUnion)]


class Packet(Structure):
    _fields_ = [('version', c_uint8), ('seq', c_uint16), ('message', Message)]


MAX_ENCODED = 160
CAUSES = ('cobs', 'short', 'crc', 'version', 'type', 'length', 'oversize')   # lls_bad_cause order


class FrameDecoder(Structure):
    _fields_ = [('version', c_uint8), ('discarding', c_uint8), ('length', c_uint16),
                ('buffer', c_uint8 * MAX_ENCODED), ('body', c_uint8 * (MAX_ENCODED - 1)),
                ('body_length', c_uint16), ('frames', c_uint32), ('bytes', c_uint32),
                ('bad', c_uint32 * len(CAUSES)), ('last_cause', c_uint8), ('has_bad_version', c_uint8),
                ('last_bad_version', c_uint8)]


# C enums
COBS_OK, COBS_CAPACITY = 0, 1
PARSE_CAUSES = {0: '', 1: 'short', 2: 'version', 3: 'type', 4: 'length'}
FRAME_NONE, FRAME_VALID, FRAME_BAD = 0, 1, 2

# ---------------------------------------------------------------- the library


def _build(tmp_path_factory):
    build = tmp_path_factory.mktemp('fwbuild')
    subprocess.run(['cmake', '-S', str(FIRMWARE), '-B', str(build), '-DCMAKE_BUILD_TYPE=Release'], check=True,
                   stdout=subprocess.DEVNULL)
    subprocess.run(['cmake', '--build', str(build), '--target', 'lls_firmware'], check=True,
                   stdout=subprocess.DEVNULL)
    return build / 'liblls_firmware.so'


@pytest.fixture(scope='module')
def lib(tmp_path_factory):
    path = os.environ.get('LLS_FIRMWARE_LIB') or str(_build(tmp_path_factory))
    so = ctypes.CDLL(path)
    u8p = POINTER(c_uint8)
    sig = {
        'lls_crc32': (c_uint32, [u8p, c_size_t]),
        'lls_crc32_update': (c_uint32, [c_uint32, u8p, c_size_t]),
        'lls_cobs_max_encoded_length': (c_size_t, [c_size_t]),
        'lls_cobs_encode': (c_int, [u8p, c_size_t, u8p, c_size_t, POINTER(c_size_t)]),
        'lls_cobs_decode': (c_int, [u8p, c_size_t, u8p, c_size_t, POINTER(c_size_t)]),
        'lls_payload_size': (c_size_t, [c_uint8]),
        'lls_pack_payload': (c_size_t, [POINTER(Message), u8p, c_size_t]),
        'lls_pack_body': (c_size_t, [POINTER(Message), c_uint16, u8p, c_size_t]),
        'lls_pack_body_version': (c_size_t, [POINTER(Message), c_uint16, c_uint8, u8p, c_size_t]),
        'lls_parse_body': (c_int, [u8p, c_size_t, c_uint8, POINTER(Packet)]),
        'lls_frame_encode_body': (c_size_t, [u8p, c_size_t, u8p, c_size_t]),
        'lls_frame_encode': (c_size_t, [POINTER(Message), c_uint16, u8p, c_size_t]),
        'lls_frame_encode_version': (c_size_t, [POINTER(Message), c_uint16, c_uint8, u8p, c_size_t]),
        'lls_frame_decoder_init': (None, [POINTER(FrameDecoder), c_uint8]),
        'lls_frame_decoder_reset': (None, [POINTER(FrameDecoder)]),
        'lls_frame_decoder_push': (c_int, [POINTER(FrameDecoder), c_uint8, c_void_p]),
        'lls_frame_decoder_feed': (c_size_t, [POINTER(FrameDecoder), c_void_p, c_size_t, c_void_p, POINTER(c_int)]),
        'lls_frame_decoder_bad_total': (c_uint32, [POINTER(FrameDecoder)]),
    }
    for name, (restype, argtypes) in sig.items():
        fn = getattr(so, name)
        fn.restype, fn.argtypes = restype, argtypes
    return so


GUARD = 16   # bytes past a buffer's capacity that must stay untouched


def buf(data=b'', size=None):
    """A C byte array holding data, with room for size bytes (+ GUARD canary bytes of 0xA5)."""
    size = len(data) if size is None else size
    arr = (c_uint8 * (size + GUARD))(*([0xA5] * (size + GUARD)))
    ctypes.memmove(arr, bytes(data), len(data))
    return arr


def guard_intact(arr, size):
    return bytes(arr)[size:] == b'\xa5' * GUARD


def c_crc(lib, data):
    return lib.lls_crc32(buf(data), len(data))


def c_cobs(lib, fn, data, capacity):
    out, n = buf(size=capacity), c_size_t(12345)
    rc = fn(buf(data), len(data), out, capacity, byref(n))
    assert guard_intact(out, capacity), 'wrote past the capacity'
    return rc, bytes(out)[:n.value]


def c_pack_body(lib, msg, seq, version=None, capacity=200):
    out = buf(size=capacity)
    if version is None:
        n = lib.lls_pack_body(byref(msg), seq, out, capacity)
    else:
        n = lib.lls_pack_body_version(byref(msg), seq, version, out, capacity)
    assert guard_intact(out, capacity)
    return bytes(out)[:n]


def c_parse(lib, body, version=p.PROTOCOL_VERSION):
    pkt = Packet()
    cause = lib.lls_parse_body(buf(body), len(body), version, byref(pkt))
    return PARSE_CAUSES[cause], pkt


def new_decoder(lib, version=p.PROTOCOL_VERSION):
    dec = FrameDecoder()
    lib.lls_frame_decoder_init(byref(dec), version)
    return dec


def c_feed_all(lib, dec, data):
    """Feed data; the bodies and packets of the valid frames it completes."""
    bodies, packets = [], []
    arr, pos = buf(data), 0
    while pos < len(data):
        pkt, status = Packet(), c_int(-1)
        used = lib.lls_frame_decoder_feed(byref(dec), ctypes.addressof(arr) + pos, len(data) - pos, byref(pkt),
                                          byref(status))
        assert 1 <= used <= len(data) - pos
        pos += used
        if status.value == FRAME_VALID:
            bodies.append(bytes(dec.body[:dec.body_length]))
            packets.append(pkt)
        else:
            assert status.value == FRAME_NONE and pos == len(data)
    return bodies, packets


def counters(dec):
    return {cause: dec.bad[i] for i, cause in enumerate(CAUSES) if dec.bad[i]}


# ---------------------------------------------------------------- Python message <-> C message

SIMPLE = (p.Hello, p.Heartbeat, p.Arm, p.Impedance, p.Current, p.State, p.BoardInfo, p.ContactEvent, p.PlanAck)
MEMBER = {p.MsgType.HELLO: 'hello', p.MsgType.HEARTBEAT: 'heartbeat', p.MsgType.ARM: 'arm',
          p.MsgType.CONFIG: 'config', p.MsgType.IMPEDANCE: 'impedance', p.MsgType.CURRENT: 'current',
          p.MsgType.STANCE_PLAN: 'stance_plan', p.MsgType.SWING_PLAN: 'swing_plan', p.MsgType.STATE: 'state',
          p.MsgType.BOARD_INFO: 'board_info', p.MsgType.CONTACT_EVENT: 'contact_event',
          p.MsgType.PLAN_ACK: 'plan_ack'}


def _set(struct_, name, value):
    if isinstance(value, tuple):
        getattr(struct_, name)[:] = list(value)
    else:
        setattr(struct_, name, value)


def to_c(msg):
    """The C lls_message of a Python message (field by field, same names)."""
    c = Message(type=int(msg.TYPE))
    member = getattr(c, MEMBER[msg.TYPE])
    if isinstance(msg, SIMPLE):
        for f in fields(msg):
            _set(member, f.name, getattr(msg, f.name))
    elif isinstance(msg, (p.StancePlanMsg, p.SwingPlanMsg)):
        for f in fields(msg.plan):
            value = getattr(msg.plan, f.name)
            _set(member, f.name, p.side_code(value) if f.name == 'side' else value)
    else:   # Config
        member.watchdog_ms, member.state_decimation = msg.watchdog_ms, msg.state_decimation
        for i, m in enumerate(msg.motors):
            for f in fields(m):
                setattr(member.motors[i], f.name, getattr(m, f.name))
        sv, s = msg.servo, member.servo
        s.l0, s.l_dev, s.step_period = sv.l0, sv.l_dev, sv.step_period
        s.crank.min_reset_time, s.crank.stance_time_weight = sv.crank.min_reset_time, sv.crank.stance_time_weight
        s.crank.adapt_stance_time = int(sv.crank.adapt_stance_time)
        s.crank.reset_profile = 1 if sv.crank.reset_profile == 'hermite' else 0   # LLS_RESET_HERMITE / RAMP_HOLD
        s.swing.min_recirculation_time, s.swing.stance_time_weight = (sv.swing.min_recirculation_time,
                                                                      sv.swing.stance_time_weight)
        s.swing.adapt_stance_time = int(sv.swing.adapt_stance_time)
        s.debounce_samples = sv.debounce.samples
    return c


def _get(struct_, name):
    value = getattr(struct_, name)
    return tuple(value) if isinstance(value, ctypes.Array) else value


def from_c(c):
    """The Python message of a C lls_message."""
    cls = p.MESSAGE_CLASSES[c.type]
    member = getattr(c, MEMBER[c.type])
    if cls in SIMPLE:
        return cls(*[_get(member, f.name) for f in fields(cls)])
    if cls in (p.StancePlanMsg, p.SwingPlanMsg):
        plan_cls = StancePlan if cls is p.StancePlanMsg else SwingPlan
        return cls(plan_cls(*[p.side_name(member.side) if f.name == 'side' else getattr(member, f.name)
                              for f in fields(plan_cls)]))
    motors = tuple(p.MotorConfig(m.counts_per_rev, m.gear_ratio, m.current_limit, m.torque_gain)
                   for m in member.motors)
    s = member.servo
    assert s.crank.reset_profile in (0, 1) and s.crank.adapt_stance_time in (0, 1)
    servo = ServoConfig(s.l0, s.l_dev, s.step_period,
                        CrankGains(min_reset_time=s.crank.min_reset_time, stance_time_weight=s.crank.stance_time_weight,
                                   adapt_stance_time=bool(s.crank.adapt_stance_time),
                                   reset_profile='hermite' if s.crank.reset_profile == 1 else 'ramp_hold'),
                        SwingGains(min_recirculation_time=s.swing.min_recirculation_time,
                                   stance_time_weight=s.swing.stance_time_weight,
                                   adapt_stance_time=bool(s.swing.adapt_stance_time)),
                        DebounceParams(s.debounce_samples))
    return p.Config(member.watchdog_ms, motors, servo, member.state_decimation)


# ---------------------------------------------------------------- CRC-32


def test_crc_check_value(lib):
    assert c_crc(lib, b'123456789') == 0xCBF43926          # CRC-32/ISO-HDLC's catalogued check value
    assert c_crc(lib, b'') == 0
    assert lib.lls_crc32(None, 0) == 0
    # Catalogued values (the CRC RevEng / IEEE 802.3 CRC of these strings).
    assert c_crc(lib, b'a') == 0xE8B7BE43
    assert c_crc(lib, b'The quick brown fox jumps over the lazy dog') == 0x414FA339


@PROPERTY
@given(st.binary(max_size=400), st.binary(max_size=100))
def test_crc_equals_zlib_and_chains(lib, a, b):
    assert c_crc(lib, a) == zlib.crc32(a)
    assert c_crc(lib, a + b) == zlib.crc32(a + b) == lib.lls_crc32_update(c_crc(lib, a), buf(b), len(b))


# ---------------------------------------------------------------- COBS

# Published vectors (Cheshire & Baker's COBS; the Wikipedia article's examples).
COBS_VECTORS = [
    (b'', b'\x01'),
    (b'\x00', b'\x01\x01'),
    (b'\x00\x00', b'\x01\x01\x01'),
    (b'\x00\x11\x00', b'\x01\x02\x11\x01'),
    (b'\x11\x22\x00\x33', b'\x03\x11\x22\x02\x33'),
    (b'\x11\x22\x33\x44', b'\x05\x11\x22\x33\x44'),
    (b'\x11\x00\x00\x00', b'\x02\x11\x01\x01\x01'),
    (bytes(range(1, 255)), b'\xff' + bytes(range(1, 255))),                              # 254 non-zero
    (bytes(range(0, 255)), b'\x01\xff' + bytes(range(1, 255))),
    (bytes(range(1, 256)), b'\xff' + bytes(range(1, 255)) + b'\x02\xff'),
    (bytes(range(2, 256)) + b'\x00', b'\xff' + bytes(range(2, 256)) + b'\x01\x01'),
]


@pytest.mark.parametrize('raw, encoded', COBS_VECTORS)
def test_cobs_vectors(lib, raw, encoded):
    assert cobs.encode(raw) == encoded      # the vectors are the package's convention too
    assert c_cobs(lib, lib.lls_cobs_encode, raw, len(encoded)) == (COBS_OK, encoded)
    assert c_cobs(lib, lib.lls_cobs_decode, encoded, len(raw)) == (COBS_OK, raw)
    # One byte less of room: refused, nothing written past it.
    assert c_cobs(lib, lib.lls_cobs_encode, raw, len(encoded) - 1)[0] == COBS_CAPACITY
    if raw:
        assert c_cobs(lib, lib.lls_cobs_decode, encoded, len(raw) - 1)[0] == COBS_CAPACITY


# Byte strings with long zero-free runs (the 254-byte block boundary) as well as zeros.
cobs_inputs = st.one_of(
    st.binary(max_size=700),
    st.lists(st.one_of(st.binary(min_size=250, max_size=260).map(lambda b: b.replace(b'\x00', b'\x07')),
                       st.just(b'\x00'), st.binary(max_size=8)), max_size=4).map(b''.join))


@PROPERTY
@given(cobs_inputs, st.integers(0, 8))
def test_cobs_round_trip_equals_package(lib, raw, slack):
    encoded = cobs.encode(raw)
    assert lib.lls_cobs_max_encoded_length(len(raw)) == cobs.max_encoded_length(len(raw)) >= len(encoded)
    rc, c_encoded = c_cobs(lib, lib.lls_cobs_encode, raw, len(encoded) + slack)
    assert (rc, c_encoded) == (COBS_OK, encoded)
    assert b'\x00' not in c_encoded
    assert c_cobs(lib, lib.lls_cobs_decode, c_encoded, len(raw) + slack) == (COBS_OK, raw)
    if encoded:
        rc, _ = c_cobs(lib, lib.lls_cobs_encode, raw, len(encoded) - 1 - slack % len(encoded))
        assert rc == COBS_CAPACITY


@PROPERTY
@given(st.one_of(st.binary(max_size=300), st.binary(max_size=300).map(lambda b: b.replace(b'\x00', b'\x03'))))
def test_cobs_decode_malformed_is_an_error_like_the_package(lib, data):
    try:
        expected = cobs.decode(data)
    except cobs.DecodeError:
        expected = None
    rc, out = c_cobs(lib, lib.lls_cobs_decode, data, max(len(data), 1))
    if expected is None:
        assert rc not in (COBS_OK, COBS_CAPACITY) and out == b''
    else:
        assert (rc, out) == (COBS_OK, expected)
    # Too little room never writes past it.
    for capacity in (0, len(data) // 2):
        rc, _ = c_cobs(lib, lib.lls_cobs_decode, data, capacity)
        if expected is not None and len(expected) > capacity:
            assert rc == COBS_CAPACITY


# ---------------------------------------------------------------- body layouts from docs/serial_protocol.md

DOC_PAYLOAD_SIZES = {0x01: 4, 0x02: 4, 0x03: 1, 0x04: 126, 0x05: 85, 0x06: 17, 0x07: 93, 0x08: 45, 0x81: 80,
                     0x82: 10, 0x83: 38, 0x84: 9}


def test_payload_sizes_are_the_documented_ones(lib):
    for t in range(256):
        assert lib.lls_payload_size(t) == DOC_PAYLOAD_SIZES.get(t, 0)
    for t, size in DOC_PAYLOAD_SIZES.items():
        assert p.MESSAGE_CLASSES[t].LAYOUT.size == size


def _doc_fields(t):
    """(offset, struct code, path into the C member, value) of every field of type t, from the doc's tables;
    each value distinct, exact in its type."""
    rows = []
    if t in (0x01, 0x02):
        rows = [(0, 'I', ('host_time_us',), 0x89ABCDEF)]
    elif t == 0x03:
        rows = [(0, 'B', ('action',), 1)]
    elif t == 0x04:
        rows = [(0, 'H', ('watchdog_ms',), 0xA1B2), (2, 'H', ('state_decimation',), 0x0305)]
        for i in range(NM):
            rows += [(4 + 16 * i, 'I', ('motors', i, 'counts_per_rev'), 0x01020304 + 0x11 * i),
                     (8 + 16 * i, 'f', ('motors', i, 'gear_ratio'), 10.5 + i),
                     (12 + 16 * i, 'f', ('motors', i, 'current_limit'), -2.25 - i),
                     (16 + 16 * i, 'f', ('motors', i, 'torque_gain'), 0.125 * (i + 1))]
        rows += [(68, 'd', ('servo', 'l0'), 0.14), (76, 'd', ('servo', 'l_dev'), 0.015),
                 (84, 'd', ('servo', 'step_period'), 0.16), (92, 'd', ('servo', 'crank', 'min_reset_time'), 0.04),
                 (100, 'd', ('servo', 'crank', 'stance_time_weight'), 0.3),
                 (108, 'd', ('servo', 'swing', 'min_recirculation_time'), 0.05),
                 (116, 'd', ('servo', 'swing', 'stance_time_weight'), 0.7),
                 (124, 'B', ('servo', 'debounce_samples'), 3)]
    elif t == 0x05:
        rows = [(0, 'B', ('mask',), 0x0B), (1, 'I', ('sample_time_us',), 0xFEDCBA98)]
        for i in range(NM):
            for k, name in enumerate(('position', 'velocity', 'effort', 'kp', 'kd')):
                rows.append((5 + 4 * k + 20 * i, 'f', (name, i), 1.5 * (k + 1) + 100.0 * i))
    elif t == 0x06:
        rows = [(0, 'B', ('mask',), 0x06)] + [(1 + 4 * i, 'f', ('current', i), -1.75 + i) for i in range(NM)]
    elif t == 0x07:
        names = ('omega', 'crank_phase_td', 'kp', 'kd', 'reset_fraction', 'yaw_kp', 'yaw_kd', 'yaw_td',
                 'yaw_rate_td', 'stance_time', 'course')
        rows = [(0, 'B', ('side',), 1), (1, 'I', ('step_index',), 0xDEADBEEF)] + [
            (5 + 8 * k, 'd', (name,), math.pi / (k + 2)) for k, name in enumerate(names)]
    elif t == 0x08:
        names = ('hip_target', 'kp', 'kd', 'inertia_feedforward', 'recirculation_fraction')
        rows = [(0, 'B', ('side',), 0), (1, 'I', ('step_index',), 4000000000)] + [
            (5 + 8 * k, 'd', (name,), -math.e / (k + 1)) for k, name in enumerate(names)]
    elif t == 0x81:
        rows = [(0, 'Q', ('board_time_us',), 0x0102030405060708), (8, 'H', ('last_command_seq',), 0x1122),
                (10, 'H', ('last_rx_seq',), 0x3344), (12, 'H', ('faults',), 0x00A5), (14, 'B', ('status',), 0x1B),
                (15, 'B', ('contacts',), 0x02), (16, 'H', ('rx_bad_frames',), 0xBEEF)]
        for i in range(NM):
            rows += [(18 + 12 * i, 'i', ('counts', i), -123456 * (i + 1)), (22 + 12 * i, 'f', ('rate', i), 0.5 + i),
                     (26 + 12 * i, 'f', ('current', i), -0.25 - i)]
        rows += [(66, 'I', ('step_index',), 0xC0FFEE01), (70, 'H', ('plans_loaded',), 0x0A0B),
                 (72, 'H', ('plans_rejected',), 0x0C0D), (74, 'H', ('plans_late',), 0x0E0F),
                 (76, 'f', ('yaw_rate',), -3.5)]
    elif t == 0x82:
        rows = [(0, 'H', ('firmware_version',), 3), (2, 'B', ('motor_count',), 4), (3, 'B', ('board_id',), 0x7E),
                (4, 'H', ('watchdog_ms',), 200), (6, 'I', ('boot_count',), 0x01020304)]
    elif t == 0x83:
        rows = [(0, 'Q', ('board_time_us',), 0xF0E0D0C0B0A09080), (8, 'B', ('leg',), 1), (9, 'B', ('kind',), 1),
                (10, 'd', ('hip_angle',), 0.3125), (18, 'd', ('crank_angle',), -2.5), (26, 'd', ('yaw',), 1e-3),
                (34, 'I', ('step_index',), 0x89ABCDEF)]
    elif t == 0x84:
        rows = [(0, 'H', ('seq',), 0xFFFE), (2, 'B', ('kind',), 1), (3, 'B', ('leg',), 0xFF),
                (4, 'I', ('step_index',), 0x00010203), (8, 'B', ('result',), 10)]
    return rows


def _walk(root, path):
    for step in path[:-1]:
        root = root[step] if isinstance(step, int) else getattr(root, step)
    return root, path[-1]


def _c_set(root, path, value):
    parent, last = _walk(root, path)
    if isinstance(last, int):
        parent[last] = value
    else:
        setattr(parent, last, value)


def _c_get(root, path):
    parent, last = _walk(root, path)
    return parent[last] if isinstance(last, int) else getattr(parent, last)


# CONFIG flags (doc: 0x01 crank adapt, 0x02 swing adapt, 0x04 crank reset profile hermite).
CONFIG_FLAG_CASES = [((0, 0, 0), 0x00), ((1, 0, 0), 0x01), ((0, 1, 0), 0x02), ((0, 0, 1), 0x04), ((1, 1, 1), 0x07)]


@pytest.mark.parametrize('t', sorted(DOC_PAYLOAD_SIZES))
def test_pack_writes_the_documented_offsets(lib, t):
    rows = _doc_fields(t)
    msg = Message(type=t)
    member = getattr(msg, MEMBER[t])
    for _, _, path, value in rows:
        _c_set(member, path, value)
    flag_cases = CONFIG_FLAG_CASES if t == 0x04 else [(None, None)]
    for flags, flag_byte in flag_cases:
        if flags is not None:
            member.servo.crank.adapt_stance_time, member.servo.swing.adapt_stance_time = flags[:2]
            member.servo.crank.reset_profile = flags[2]
        body = c_pack_body(lib, msg, 0x1234)
        assert body[:4] == bytes([4, t, 0x34, 0x12])            # version 4, type, seq LE
        payload = body[4:]
        assert len(payload) == DOC_PAYLOAD_SIZES[t]
        covered = set()
        for offset, code, path, value in rows:
            (got,) = struct.unpack_from('<' + code, payload, offset)
            assert got == value, (offset, path)
            covered |= set(range(offset, offset + struct.calcsize(code)))
        if flag_byte is not None:
            assert payload[125] == flag_byte
            covered.add(125)
        assert covered == set(range(DOC_PAYLOAD_SIZES[t])), 'the doc table covers every byte'


@pytest.mark.parametrize('t', sorted(DOC_PAYLOAD_SIZES))
def test_parse_reads_the_documented_offsets(lib, t):
    rows = _doc_fields(t)
    payload = bytearray(DOC_PAYLOAD_SIZES[t])
    for offset, code, _, value in rows:
        struct.pack_into('<' + code, payload, offset, value)
    flag_cases = CONFIG_FLAG_CASES if t == 0x04 else [(None, None)]
    for flags, flag_byte in flag_cases:
        if flag_byte is not None:
            payload[125] = flag_byte | 0xF8         # undefined bits are ignored
        cause, pkt = c_parse(lib, bytes([4, t, 0xCD, 0xAB]) + bytes(payload))
        assert cause == '' and (pkt.version, pkt.seq, pkt.message.type) == (4, 0xABCD, t)
        member = getattr(pkt.message, MEMBER[t])
        for offset, _, path, value in rows:
            assert _c_get(member, path) == value, (offset, path)
        if flags is not None:
            s = member.servo
            assert (s.crank.adapt_stance_time, s.swing.adapt_stance_time, s.crank.reset_profile) == flags


def test_pack_masks_like_the_reference(lib):
    """What Python's payload() masks, the C packer masks: channel masks to 4 bits, debounce to 255,
    a plan's step index to 32 bits."""
    imp = Message(type=0x05)
    imp.impedance.mask = 0xFF
    assert c_pack_body(lib, imp, 0)[4] == 0x0F
    cur = Message(type=0x06)
    cur.current.mask = 0xF3
    assert c_pack_body(lib, cur, 0)[4] == 0x03
    cfg = Message(type=0x04)
    cfg.config.servo.debounce_samples = 1000
    assert c_pack_body(lib, cfg, 0)[4 + 124] == 0xFF
    plan = Message(type=0x07)
    plan.stance_plan.step_index = (5 << 32) + 7
    assert c_pack_body(lib, plan, 0)[5:9] == struct.pack('<I', 7)


def test_pack_refuses_unknown_types_and_small_buffers(lib):
    msg = Message(type=0x09)
    assert c_pack_body(lib, msg, 1) == b''
    msg = Message(type=0x04)
    for capacity in (0, 3, 4, 129):
        assert c_pack_body(lib, msg, 1, capacity=capacity) == b''      # guard bytes checked inside
    assert len(c_pack_body(lib, msg, 1, capacity=130)) == 130
    out = buf(size=126)
    assert lib.lls_pack_payload(byref(msg), out, 126) == 126 and guard_intact(out, 126)
    assert lib.lls_pack_payload(byref(msg), out, 125) == 0


# ---------------------------------------------------------------- C and Python, both ways

def _same_float(a, b):
    return (math.isnan(a) and math.isnan(b)) or struct.pack('<d', a) == struct.pack('<d', b)


@PROPERTY
@given(messages, st.integers(0, 0xFFFF))
def test_c_pack_equals_python_pack_and_parses_back(lib, msg, seq):
    py_body = p.pack_body(msg, seq)
    c_msg = to_c(msg)
    assert c_pack_body(lib, c_msg, seq) == py_body
    assert c_pack_body(lib, c_msg, seq, version=3) == p.pack_body(msg, seq, version=3)
    # Vice versa: the C parser reads Python's bytes into the same message, and Python reads C's.
    cause, pkt = c_parse(lib, py_body)
    assert cause == '' and (pkt.version, pkt.seq) == (4, seq)
    assert from_c(pkt.message) == msg
    assert p.parse_body(c_pack_body(lib, pkt.message, seq)).packet == p.Packet(seq, msg)
    # The frame: C's equals framing.encode_frame.
    out = buf(size=framing.MAX_ENCODED + 2)
    n = lib.lls_frame_encode(byref(c_msg), seq, out, framing.MAX_ENCODED + 2)
    assert bytes(out)[:n] == framing.encode_frame(msg, seq)


@PROPERTY
@given(st.sampled_from(sorted(DOC_PAYLOAD_SIZES)), st.data())
def test_any_payload_bits_parse_and_pack_back(lib, t, data):
    """Any bytes of the right size decode (NaN payloads, any leg byte, invalid configs) to the values the
    Python reference reads, and pack back to the same bytes, except the bits the packer masks (the doc's
    undefined channel-mask bits and CONFIG flag bits)."""
    size = DOC_PAYLOAD_SIZES[t]
    payload = data.draw(st.binary(min_size=size, max_size=size))
    cause, pkt = c_parse(lib, bytes([4, t, 1, 0]) + payload)
    assert cause == ''
    expected = bytearray(payload)
    if t in (0x05, 0x06):
        expected[0] &= 0x0F
    if t == 0x04:
        expected[125] &= 0x07
    assert c_pack_body(lib, pkt.message, 1)[4:] == bytes(expected)

    py = p.parse_body(bytes([4, t, 1, 0]) + payload).packet.message
    member = getattr(pkt.message, MEMBER[t])
    if isinstance(py, p.Config):
        values = struct.unpack_from('<7dBB', payload, 68)       # doc offsets 68 .. 125
        s = member.servo
        c_values = (s.l0, s.l_dev, s.step_period, s.crank.min_reset_time, s.crank.stance_time_weight,
                    s.swing.min_recirculation_time, s.swing.stance_time_weight, s.debounce_samples)
        assert all(_same_float(a, b) for a, b in zip(values[:7], c_values[:7])) and values[7] == c_values[7]
        assert (s.crank.adapt_stance_time, s.swing.adapt_stance_time, s.crank.reset_profile) == (
            values[8] & 1, (values[8] >> 1) & 1, (values[8] >> 2) & 1)
        pairs = [(getattr(py.motors[i], f.name), getattr(member.motors[i], f.name))
                 for i in range(NM) for f in fields(p.MotorConfig)]
        pairs += [(py.watchdog_ms, member.watchdog_ms), (py.state_decimation, member.state_decimation)]
    elif isinstance(py, (p.StancePlanMsg, p.SwingPlanMsg)):
        assert member.side == payload[0] and py.plan.side == p.side_name(payload[0])
        pairs = [(getattr(py.plan, f.name), getattr(member, f.name)) for f in fields(py.plan) if f.name != 'side']
    else:
        pairs = []
        for f in fields(py):
            a, b = getattr(py, f.name), _get(member, f.name)
            pairs += list(zip(a, b)) if isinstance(a, tuple) else [(a, b)]
    for a, b in pairs:
        assert (a == b) if isinstance(a, int) else _same_float(a, b)


header_bodies = st.builds(
    lambda version, t, seq, payload: bytes([version, t]) + struct.pack('<H', seq) + payload,
    st.sampled_from([1, 3, 4, 5, 0, 255]), st.one_of(st.sampled_from(sorted(DOC_PAYLOAD_SIZES)), st.integers(0, 255)),
    st.integers(0, 0xFFFF), st.binary(max_size=130))


@PROPERTY
@given(st.one_of(header_bodies, st.binary(max_size=8)), st.sampled_from([4, 1]), st.data())
def test_parse_causes_equal_python(lib, body, expected_version, data):
    if len(body) >= 4 and body[1] in DOC_PAYLOAD_SIZES and data.draw(st.booleans()):
        body = body[:4] + data.draw(st.binary(min_size=DOC_PAYLOAD_SIZES[body[1]],
                                              max_size=DOC_PAYLOAD_SIZES[body[1]]))
    py = p.parse_body(body, expected_version)
    cause, pkt = c_parse(lib, body, expected_version)
    assert cause == py.cause
    if cause == 'version':
        assert pkt.version == py.version == body[0]
    if cause == '':
        assert (pkt.seq, pkt.message.type) == (py.packet.seq, int(py.packet.message.TYPE))


# ---------------------------------------------------------------- framing


@PROPERTY
@given(st.binary(max_size=170))
def test_frame_encode_body_equals_python(lib, body):
    capacity = len(body) + 12
    out = buf(size=capacity)
    n = lib.lls_frame_encode_body(buf(body), len(body), out, capacity)
    assert guard_intact(out, capacity)
    if len(body) > 155:          # would encode longer than MAX_ENCODED: no receiver accepts it
        assert n == 0
        return
    expected = framing.frame_body(body)
    assert bytes(out)[:n] == expected and len(expected) - 2 <= framing.MAX_ENCODED
    for small in (len(expected) - 1, 1):
        out = buf(size=small)
        assert lib.lls_frame_encode_body(buf(body), len(body), out, small) == 0 and guard_intact(out, small)


def _frame(msg, seq, version=4):
    return framing.encode_frame(msg, seq, version)


def _flip(frame, pos, mask):
    b = bytearray(frame)
    b[pos % len(b)] ^= mask
    return bytes(b)


# Pieces of a stream: (wire bytes, body it must decode to or None).
pieces = st.one_of(
    st.builds(lambda m, s: (_frame(m, s), p.pack_body(m, s)), messages, st.integers(0, 0xFFFF)),
    st.builds(lambda m, s, v: (_frame(m, s, v), None), messages, st.integers(0, 0xFFFF),
              st.sampled_from([1, 2, 3, 5, 0x84])),
    st.builds(lambda b: (framing.frame_body(b), None), st.binary(max_size=150)),        # short/version/type/length
    st.builds(lambda t, seq, n: (framing.frame_body(bytes([4, t]) + struct.pack('<H', seq) + bytes(range(n))), None),
              st.sampled_from(sorted(DOC_PAYLOAD_SIZES) + [0, 0x09, 0x80, 0xFF]), st.integers(0, 0xFFFF),
              st.integers(0, 140)),
    st.builds(lambda m, pos, mask: (_flip(_frame(m, 7), pos, mask), None), messages, st.integers(1, 200),
              st.integers(1, 255)),
    st.builds(lambda m, cut: (_frame(m, 9)[:cut], None), messages, st.integers(1, 100)),
    st.builds(lambda b: (b, None), st.binary(max_size=40)),
    st.builds(lambda n, c: (bytes([c]) * n, None), st.integers(150, 420), st.integers(1, 255)),   # over-long runs
    st.builds(lambda b: (b.replace(b'\x00', b'\x01') + b'\x00', None), st.binary(min_size=155, max_size=165)),
    st.builds(lambda n: (b'\x00' * n, None), st.integers(1, 3)),
)


def _stream(parts):
    return b''.join(wire for wire, _ in parts), [body for _, body in parts if body is not None]


@PROPERTY
@given(st.lists(pieces, max_size=10), st.lists(st.integers(0, 10_000), max_size=6), st.sampled_from([4, 3]))
def test_stream_decoder_equals_python(lib, parts, cuts, version):
    """A corrupted stream: the C decoder (byte by byte) and framing.FrameDecoder (fed in random pieces)
    decode the same frames and count the same bad frames by cause; every intact frame is decoded."""
    data, intact = _stream(parts)
    py = framing.FrameDecoder(version=version)
    packets, start = [], 0
    for cut in sorted(set(c % (len(data) + 1) for c in cuts)) + [len(data)]:
        packets += py.feed(data[start:cut])
        start = cut
    dec = new_decoder(lib, version)
    bodies, c_packets = c_feed_all(lib, dec, data)
    # repr: the same values (NaN equal to NaN) of a frame that is valid by accident (a random body)
    assert [repr(p.parse_body(b, version).packet) for b in bodies] == [repr(pk) for pk in packets]
    if version == 4:
        rest = iter(bodies)
        assert all(any(b == body for b in rest) for body in intact), 'every intact frame decodes, in order'
    assert [(c.seq, c.version, c.message.type) for c in c_packets] == [
        (pk.seq, pk.version, int(pk.message.TYPE)) for pk in packets]
    assert counters(dec) == {k: v for k, v in py.stats.bad.items() if v}
    assert lib.lls_frame_decoder_bad_total(byref(dec)) == py.stats.bad_total
    assert (dec.frames, dec.bytes) == (py.stats.frames, py.stats.bytes)
    assert (dec.last_bad_version if dec.has_bad_version else None) == py.stats.last_bad_version


noise = st.lists(st.one_of(st.binary(max_size=30), st.just(b'\x00'), pieces.map(lambda piece: piece[0])),
                 max_size=8).map(b''.join)


@PROPERTY
@given(noise)
def test_decoder_byte_by_byte_counts_at_the_same_byte(lib, data):
    """Fed one byte at a time, both decoders agree after every byte; push reports what each byte completed."""
    py = framing.FrameDecoder()
    dec = new_decoder(lib)
    for byte in data:
        bad_before, frames_before = dict(py.stats.bad), py.stats.frames
        py.feed(bytes([byte]))
        status = lib.lls_frame_decoder_push(byref(dec), byte, None)
        new_bad = [cause for cause, n in py.stats.bad.items() if n > bad_before.get(cause, 0)]
        if py.stats.frames > frames_before:
            assert status == FRAME_VALID
        elif new_bad:
            assert status == FRAME_BAD and new_bad == [CAUSES[dec.last_cause]]
        else:
            assert status == FRAME_NONE
        assert dec.frames == py.stats.frames and lib.lls_frame_decoder_bad_total(byref(dec)) == py.stats.bad_total
        assert 0 <= dec.length <= MAX_ENCODED
    assert counters(dec) == {k: v for k, v in py.stats.bad.items() if v}


def test_decoder_limits_and_cases(lib):
    """The documented edge cases, each against framing.FrameDecoder and the expected counter."""
    def both(data, version=4):
        py = framing.FrameDecoder(version=version)
        py_packets = py.feed(data)
        dec = new_decoder(lib, version)
        bodies, _ = c_feed_all(lib, dec, data)
        assert counters(dec) == {k: v for k, v in py.stats.bad.items() if v}
        assert len(bodies) == len(py_packets) == dec.frames
        return counters(dec), bodies, dec

    hello = _frame(p.Hello(0x55555555), 1)
    hello_body = p.pack_body(p.Hello(0x55555555), 1)
    assert both(hello)[0:2] == ({}, [hello_body])
    assert both(b'\x00' * 50)[0] == {}                                          # idle
    assert both(b'\xff\xfe\x03' + hello)[0:2] == ({'cobs': 1}, [hello_body])   # noise before
    assert both(b'\x00\x03\x11\x22\x00')[0] == {'short': 1}                    # decodes to 2 bytes
    assert both(b'\x00\x02\x11\x00')[0] == {'short': 1}
    assert both(_flip(hello, 6, 0x40))[0] == {'crc': 1}
    counts, _, dec = both(_frame(p.Hello(5), 1, version=3))
    assert counts == {'version': 1} and (dec.has_bad_version, dec.last_bad_version) == (1, 3)
    assert both(framing.frame_body(bytes([4, 0x09, 0, 0, 1, 2, 3, 4])))[0] == {'type': 1}
    assert both(framing.frame_body(bytes([4, 0x01, 0, 0, 1, 2, 3])))[0] == {'length': 1}
    # Exactly MAX_ENCODED bytes between delimiters is decoded (here: a 151-byte payload, 'length' for HELLO);
    # one more byte is oversize, counted once however long the run, and the next frame decodes.
    body155 = bytes([4, 0x01, 0, 0]) + bytes(range(1, 152))
    framed = framing.frame_body(body155)
    assert len(framed) == MAX_ENCODED + 2
    assert both(framed)[0] == {'length': 1}
    assert both(b'\x00' + b'\x07' * 161 + b'\x00')[0] == {'oversize': 1}
    assert both(b'\x00' + b'\x07' * 160 + b'\x00')[0] == {'cobs': 1}
    assert both(b'\x07' * 10_000 + hello)[0:2] == ({'oversize': 1}, [hello_body])
    # A partial frame dropped by reset, counters kept.
    dec = new_decoder(lib)
    c_feed_all(lib, dec, hello[:-3])
    lib.lls_frame_decoder_reset(byref(dec))
    assert dec.length == 0 and c_feed_all(lib, dec, hello[-3:])[0] == [] and counters(dec) == {'cobs': 1}


@settings(max_examples=60, deadline=None, database=None)
@given(st.binary(min_size=1, max_size=3000))
def test_decoder_any_bytes_never_overflows(lib, data):
    """Random bytes (few zeros: long runs) are counted like the reference; the decoder's struct is
    never written outside its fields (a canary after it stays intact)."""
    space = (c_uint8 * (ctypes.sizeof(FrameDecoder) + GUARD))(*([0xA5] * (ctypes.sizeof(FrameDecoder) + GUARD)))
    dec = FrameDecoder.from_buffer(space)
    lib.lls_frame_decoder_init(byref(dec), 4)
    c_feed_all(lib, dec, data)
    py = framing.FrameDecoder()
    py.feed(data)
    assert counters(dec) == {k: v for k, v in py.stats.bad.items() if v}
    assert bytes(space)[ctypes.sizeof(FrameDecoder):] == b'\xa5' * GUARD


def test_random_seeded_long_stream(lib):
    """A long stream of valid frames at 1 % byte errors: the same counters as the reference."""
    rng = random.Random(4)
    msgs = [p.Hello(i) for i in range(50)] + [p.PlanAck(i, 0, 1, i * 3, 0) for i in range(50)]
    data = bytearray(b''.join(_frame(m, i) for i, m in enumerate(msgs * 4)))
    for i in range(len(data)):
        if rng.random() < 0.01:
            data[i] = rng.randrange(256)
    py = framing.FrameDecoder()
    packets = py.feed(bytes(data))
    dec = new_decoder(lib)
    bodies, _ = c_feed_all(lib, dec, bytes(data))
    assert [repr(p.parse_body(b).packet) for b in bodies] == [repr(pk) for pk in packets]
    assert counters(dec) == {k: v for k, v in py.stats.bad.items() if v} and py.stats.bad_total > 10
