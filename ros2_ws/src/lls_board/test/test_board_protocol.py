"""Round trips and byte layouts of the board protocol's messages (docs/serial_protocol.md)."""
import math
import struct
import sys
from pathlib import Path

from hypothesis import given, settings

from lls_control.contact_events import EventKind, LegEvent
from lls_control.leg_plans import PlanReject, StancePlan, SwingPlan, plan_problem
from lls_control.leg_servo import ServoConfig
from lls_board import protocol as p

sys.path.insert(0, str(Path(__file__).resolve().parent))   # board_strategies.py, next to this file
from board_strategies import messages  # noqa: E402


# Payload sizes as tabulated in docs/serial_protocol.md, section 3.
DOC_SIZES = {p.MsgType.HELLO: 4, p.MsgType.HEARTBEAT: 4, p.MsgType.ARM: 1, p.MsgType.CONFIG: 126,
             p.MsgType.IMPEDANCE: 85, p.MsgType.CURRENT: 17, p.MsgType.STANCE_PLAN: 93, p.MsgType.SWING_PLAN: 45,
             p.MsgType.STATE: 80, p.MsgType.BOARD_INFO: 10, p.MsgType.CONTACT_EVENT: 38, p.MsgType.PLAN_ACK: 9}


@settings(max_examples=300, deadline=None)
@given(messages)
def test_every_message_round_trips(msg):
    body = p.pack_body(msg, 1234)
    result = p.parse_body(body)
    assert result.cause == ''
    assert result.packet.seq == 1234 and result.packet.message == msg


def test_payload_sizes_match_the_spec():
    assert {t: p.MESSAGE_CLASSES[t].LAYOUT.size for t in p.MsgType} == DOC_SIZES


def test_state_layout_by_offset():
    """Fields sit at the documented offsets (read back with plain struct)."""
    msg = p.State(board_time_us=0x0102030405060708, last_command_seq=0xA1A2, last_rx_seq=0xB1B2,
                  faults=int(p.Fault.WATCHDOG | p.Fault.RESET), status=int(p.Status.ARMED), contacts=0b10,
                  rx_bad_frames=7, counts=(-1, 2, -3, 4), rate=(1.5, -2.5, 0.0, 8.0),
                  current=(0.5, 1.0, -1.0, 12.0))
    payload = msg.payload()
    assert struct.unpack_from('<Q', payload, 0)[0] == 0x0102030405060708
    assert struct.unpack_from('<HHH', payload, 8) == (0xA1A2, 0xB1B2, 0x0003)
    assert payload[14] == 1 and payload[15] == 2
    assert struct.unpack_from('<H', payload, 16)[0] == 7
    for i in range(4):
        assert struct.unpack_from('<iff', payload, 18 + 12 * i) == (msg.counts[i], msg.rate[i], msg.current[i])


def test_impedance_layout_by_offset():
    msg = p.Impedance(mask=0b1010, sample_time_us=0xA1B2C3D4, position=(1.0, 2.0, 3.0, 4.0),
                      velocity=(5.0, 6.0, 7.0, 8.0), effort=(9.0, 10.0, 11.0, 12.0), kp=(13.0, 14.0, 15.0, 16.0),
                      kd=(17.0, 18.0, 19.0, 20.0))
    payload = msg.payload()
    assert payload[0] == 0b1010
    assert struct.unpack_from('<I', payload, 1)[0] == 0xA1B2C3D4
    for i in range(4):
        assert struct.unpack_from('<5f', payload, 5 + 20 * i) == (
            msg.position[i], msg.velocity[i], msg.effort[i], msg.kp[i], msg.kd[i])


def test_header_and_sequence_wrap():
    body = p.pack_body(p.Arm(1), 65536 + 3)
    assert body[:4] == bytes([p.PROTOCOL_VERSION, 0x03, 3, 0])
    assert p.seq_delta(2, 65535) == 3
    assert p.seq_delta(10, 9) == 1


def test_parse_body_names_causes():
    assert p.parse_body(b'\x01\x02').cause == 'short'
    assert p.parse_body(bytes([1, 0x02, 0, 0]) + bytes(4)).cause == 'version'     # a version-1 peer
    assert p.parse_body(bytes([1, 0x02, 0, 0]) + bytes(4), expected_version=1).cause == ''
    assert p.parse_body(bytes([2, 0x02, 0, 0]) + bytes(4), expected_version=1).version == 2
    assert p.parse_body(bytes([p.PROTOCOL_VERSION, 0x7F, 0, 0])).cause == 'type'
    assert p.parse_body(bytes([p.PROTOCOL_VERSION, 0x02, 0, 0]) + bytes(3)).cause == 'length'


def test_plan_layouts_by_offset_carry_the_hosts_float64_values_exactly():
    stance = StancePlan('right', 0xA1B2C3D4, 23.372705382113082, -0.1, 6.0, 0.12, 0.95)
    payload = p.StancePlanMsg(stance).payload()
    assert payload[0] == 1 and struct.unpack_from('<I', payload, 1)[0] == 0xA1B2C3D4
    assert struct.unpack_from('<5d', payload, 5) == (stance.omega, stance.crank_phase_td, 6.0, 0.12, 0.95)
    swing = SwingPlan('left', 7, 1.04, 1.6, 0.03, 1e-4, 0.7)
    payload = p.SwingPlanMsg(swing).payload()
    assert payload[0] == 0 and struct.unpack_from('<I5d', payload, 1) == (7, 1.04, 1.6, 0.03, 1e-4, 0.7)
    for msg in (p.StancePlanMsg(stance), p.SwingPlanMsg(swing)):
        assert p.parse_body(p.pack_body(msg, 3)).packet.message == msg


def test_an_unknown_leg_byte_decodes_to_a_plan_the_validator_refuses():
    body = bytearray(p.pack_body(p.StancePlanMsg(StancePlan('left', 1, 20.0)), 1))
    body[p.HEADER.size] = 7
    plan = p.parse_body(bytes(body)).packet.message.plan
    assert plan_problem(plan) == PlanReject.BAD_SIDE


def test_contact_event_layout_and_its_leg_event():
    event = LegEvent(EventKind.LIFTOFF, 'right', 12.345678, -0.75, 41, 4.5, 0.125)
    msg = p.ContactEvent.of(event, boot_time=2.0)
    payload = msg.payload()
    assert struct.unpack_from('<QBBdddI', payload, 0) == (10_345_678, 1, 1, -0.75, 4.5, 0.125, 41)
    assert msg.leg_event(10.345678) == LegEvent(EventKind.LIFTOFF, 'right', 10.345678, -0.75, 41, 4.5, 0.125)
    assert p.ContactEvent(0, 5, 0, 0.0, 0.0, 0.0, 0).leg_event(0.0) is None


def test_a_board_without_gyro_sends_nan_for_the_yaw_and_the_host_reads_none():
    event = LegEvent(EventKind.TOUCHDOWN, 'left', 3.0, 1.0, 7, 1.57, None)
    msg = p.ContactEvent.of(event, boot_time=0.0)
    assert math.isnan(struct.unpack_from('<QBBdddI', msg.payload(), 0)[5])
    assert p.ContactEvent.from_payload(msg.payload()).leg_event(3.0) == event


def test_plan_ack_results_name_every_reject_reason():
    assert {r.reason for r in p.PlanResult if r.reason is not None} == set(PlanReject)
    assert p.PlanResult.of(None) == p.PlanResult.LOADED
    assert p.PlanResult.of(PlanReject.STEP_PAST).reason == PlanReject.STEP_PAST
    assert p.PlanAck(0xBEEF, 1, 0, 9, 9).payload() == struct.pack('<HBBIB', 0xBEEF, 1, 0, 9, 9)


def test_config_carries_the_servo_configuration_and_the_decimation():
    servo = ServoConfig(l0=0.15, l_dev=0.02, step_period=0.17)
    motors = tuple(p.MotorConfig(2048, 20.0 + i, 12.0, 0.5) for i in range(4))
    msg = p.Config(200, motors, servo, 5)
    payload = msg.payload()
    assert struct.unpack_from('<HH', payload, 0) == (200, 5)
    assert struct.unpack_from('<3d', payload, 68) == (0.15, 0.02, 0.17)
    assert p.Config.from_payload(payload) == msg
    bad = bytearray(payload)
    struct.pack_into('<d', bad, 68, -1.0)                  # l0 < 0: decodes, with no servo, for the board to refuse
    assert p.Config.from_payload(bytes(bad)).servo is None


def test_state_carries_the_gyro_rate_as_float32_and_nan_for_none():
    base = dict(board_time_us=1, last_command_seq=0, last_rx_seq=0, faults=0, status=0, contacts=0,
                rx_bad_frames=0, counts=(0, 0, 0, 0), rate=(0.0,) * 4, current=(0.0,) * 4)
    with_gyro = p.State.from_payload(p.State(**base, yaw_rate=-0.75).payload())
    assert with_gyro.yaw_rate == -0.75                     # exact in float32
    assert struct.unpack_from('<f', p.State(**base, yaw_rate=-0.75).payload(), 76)[0] == -0.75
    assert math.isnan(p.State.from_payload(p.State(**base).payload()).yaw_rate)
