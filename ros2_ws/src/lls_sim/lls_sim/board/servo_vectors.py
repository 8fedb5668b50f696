"""Test vectors of the board's leg servo: every call the MuJoCo loop made to the firmware's servo, in order.

A vector is what the standalone MuJoCo loop (lls_sim.mujoco_model.runner's SimLoop,
period by period) gave the firmware's servo (``firmware/src/servo.c``, in the host build
liblls_firmware.so the sim loads) over one run, and the CRC-32 of everything the
servo answered. The firmware's replay program (``firmware/test/qemu/test_servo_vectors.c``),
built for the host and as a Cortex-M7 ELF for QEMU's mps2-an500, makes the same
calls and must compute the same CRC: the board's binary computes what the sim ran,
bit for bit (ros2_ws/src/lls_board/test/test_servo_vectors.py).

Recording (:func:`record`): :class:`_RecordingBackend` is the MuJoCo backend
(lls_sim.mujoco_model.mujoco_backend) stepping every period from Python, with the
period's sense made with the two calls lls_loop_begin makes (lls_plant_servo_input,
then lls_servo_sense on the loop's servo), so that the sample is seen; the plan
loads are seen by wrapping the servo's ``offer``; the setpoints are the plant's
after lls_loop_finish (lls_servo_command's output, which lls_plant_step only reads).
The run is lls_sim's own (runner.run, climb._trial_run) with SimLoop's backend
swapped for the recording one, and it runs
exactly as without the recorder (:func:`check_recorder`: the same events and the
same logged trajectory, bit for bit).

The vector file (plain form; little-endian; the C structs' bytes as the x86-64
SysV and the ARM AAPCS ABIs lay them out, which agree: 8-byte aligned doubles and
int64; padding bytes zero)::

    header (80 bytes)
      char     magic[8]          "LLSSVEC1"
      uint32   version           1
      uint32   periods           control periods recorded
      uint32   loads             plan loads recorded
      uint32   checkpoint_every  a 'K' record after every this many periods
      uint32   output_crc        CRC-32 (zlib.crc32, the firmware's lls_crc32) of the whole output stream
      uint32   output_bytes      the output stream's length
      uint32   flags             bit 0: the crank's reset profile is hermite (libm pow runs)
      uint32   reserved          0
      char     name[40]          e.g. "level_1.0", NUL padded
    init (lls_servo_init's arguments; the sim's init succeeded)
      lls_servo_config config    (80 bytes)
      lls_servo_input  input     (56)
      lls_stance_plan  stance[2] (2 x 104)
      lls_swing_plan   swing[2]  (2 x 56)
    records, a tag byte and its payload each, in the order the sim called the servo:
      'P' lls_servo_input (56)               a period begins: lls_servo_sense(input)
      'S' double time, lls_stance_plan (104)  lls_servo_load_stance(plan, time)
      'W' double time, lls_swing_plan (56)   lls_servo_load_swing(plan, time)
      'C'                                    lls_servo_command(the period's input time): it ends
      'K' uint32 crc                         the CRC of the output stream so far (after a 'C')
      'E'                                    the end

The output stream (hashed, never stored), in call order::

    init:     uint8 lls_servo_init's verdict (lls_plan_result)
    'P':      uint8 n_events, then n_events x (uint8 kind, side, has_yaw; double time, hip_angle,
              crank_angle, yaw; int64 step_index), packed: 43 bytes each
    'S', 'W': uint8 the load's verdict (lls_plan_result)
    'C':      lls_joint_setpoint[4] (position, velocity, effort, kp, kd each: 160 bytes)
    'E':      lls_servo_counters (60 bytes)

Stored form (``firmware/test/vectors/<name>.svec.xz``, :func:`encode`): 20 s at 1 kHz
is 1.2 MB plain and 3.2 MB of output, so only the inputs and the CRCs are kept, and
the inputs compactly: the file without the 'P' payloads, then the period samples by
column (time as bit-pattern differences, the joint angles as encoder-count
differences: an angle is the plant's count x resolution exactly, else stored as its
double; the flags; the gyro's doubles), all xz-compressed. ~160 KB a vector, most of
it the gyro's noise. :func:`expand` writes the plain file the C program reads.

Regenerate the stored vectors (about 15 s)::

    source scripts/env.sh && python -m lls_sim.board.servo_vectors record [--check]
    python -m lls_sim.board.servo_vectors record --only level_1.0 --duration 2 --out /tmp/v
    python -m lls_sim.board.servo_vectors info ros2_ws/src/lls_board/firmware/test/vectors/*.svec.xz

Only recording needs lls_sim (the MuJoCo loop); reading, replaying through the host
library, truncating and storing vectors need lls_board alone.
"""
from __future__ import annotations

import argparse
import ctypes
import lzma
import os
import struct
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Iterable, Optional, Tuple

from lls_board import firmware_library as fw

MAGIC = b"LLSSVEC1"
VERSION = 1
HEADER = struct.Struct("<8s8I40s")
INIT_SIZE = 80 + 56 + 2 * 104 + 2 * 56
EVENT = struct.Struct("<BBBddddq")
CHECKPOINT_EVERY = 1000
FLAG_HERMITE = 1
SUFFIX = ".svec.xz"
TAG_PERIOD, TAG_STANCE, TAG_SWING, TAG_COMMAND, TAG_CHECKPOINT, TAG_END = b"P", b"S", b"W", b"C", b"K", b"E"
RECORD_SIZE = {TAG_PERIOD: 56, TAG_STANCE: 8 + 104, TAG_SWING: 8 + 56, TAG_COMMAND: 0, TAG_CHECKPOINT: 4}

#: The stored vectors: name -> (kind, value, duration [s]). "level": runner.run(RunConfig(speed=value)) on
#: lls_description/robot.yaml; "climb": climb._trial_run(ClimbTrial(value [deg], design="climbing")).
VECTORS: Dict[str, Tuple[str, float, float]] = {
    "level_0.6": ("level", 0.6, 20.0),
    "level_1.0": ("level", 1.0, 20.0),
    "level_1.4": ("level", 1.4, 20.0),
    "climb_10deg": ("climb", 10.0, 20.0),
}


def source_dir() -> Path:
    """firmware/test/vectors in the source tree ($LLS_ROOT, which scripts/env.sh sets, else from this file)."""
    root = os.environ.get("LLS_ROOT")
    if root:
        return Path(root) / "ros2_ws" / "src" / "lls_board" / "firmware" / "test" / "vectors"
    return Path(__file__).resolve().parents[3] / "lls_board" / "firmware" / "test" / "vectors"


# ---------------------------------------------------------------------------------------------- writing
def _fresh(struct_type, src):
    """A copy of a ctypes structure made field by field (so its padding is zero, whatever src's holds)."""
    copy = struct_type()
    for name, field_type in struct_type._fields_:
        value = getattr(src, name)
        if isinstance(value, ctypes.Structure):
            value = _fresh(field_type, value)
        elif isinstance(value, ctypes.Array):
            value = field_type(*value)
        setattr(copy, name, value)
    return copy


def event_bytes(events, n: int) -> bytes:
    """The output stream's bytes of one lls_servo_sense: n, then its events, packed."""
    return bytes((n,)) + b"".join(EVENT.pack(e.kind, e.side, e.has_yaw, e.time, e.hip_angle, e.crank_angle, e.yaw,
                                             e.step_index) for e in events[:n])


class VectorWriter:
    """Builds a vector (the plain form) and its output stream's CRC as the servo's calls come."""

    def __init__(self, name: str, checkpoint_every: int = CHECKPOINT_EVERY):
        if len(name.encode()) >= 40:
            raise ValueError(f"vector name {name!r} is longer than 39 bytes")
        self.name = name
        self.checkpoint_every = checkpoint_every
        self.init_bytes = b""
        self.records = bytearray()
        self.crc = 0
        self.output_bytes = 0
        self.periods = 0
        self.loads = 0
        self.flags = 0
        self.open_period: Optional[float] = None      # the time of a period sensed and not yet commanded

    def _out(self, data: bytes) -> None:
        self.crc = zlib.crc32(data, self.crc)
        self.output_bytes += len(data)

    def init(self, config, input_, stance, swing, verdict: int) -> None:
        self.init_bytes = (bytes(_fresh(fw.ServoConfigC, config)) + bytes(_fresh(fw.ServoInputC, input_))
                           + b"".join(bytes(_fresh(fw.StancePlanC, s)) for s in stance)
                           + b"".join(bytes(_fresh(fw.SwingPlanC, s)) for s in swing))
        if config.crank.reset_profile == 1:
            self.flags |= FLAG_HERMITE
        self._out(bytes((verdict,)))

    def period(self, input_, events, n: int) -> None:
        if self.open_period is not None:
            raise RuntimeError("a period sensed before the last one was commanded")
        self.records += TAG_PERIOD + bytes(_fresh(fw.ServoInputC, input_))
        self._out(event_bytes(events, n))
        self.open_period = input_.time

    def load(self, plan, time: float, verdict: int) -> None:
        if self.open_period is None:
            raise RuntimeError("a plan load outside a period")
        tag = TAG_STANCE if isinstance(plan, fw.StancePlanC) else TAG_SWING
        self.records += tag + struct.pack("<d", time) + bytes(_fresh(type(plan), plan))
        self.loads += 1
        self._out(bytes((verdict,)))

    def command(self, time: float, setpoints) -> None:
        if self.open_period is None or time != self.open_period:
            raise RuntimeError(f"a command at {time!r} s is not the sensed period's ({self.open_period!r})")
        self.records += TAG_COMMAND
        self._out(bytes(setpoints))
        self.open_period = None
        self.periods += 1
        if self.periods % self.checkpoint_every == 0:
            self.records += TAG_CHECKPOINT + struct.pack("<I", self.crc)

    def finish(self, counters) -> bytes:
        """The whole vector, plain."""
        if self.open_period is not None:
            raise RuntimeError("the last period was sensed and not commanded")
        self._out(bytes(counters))
        header = HEADER.pack(MAGIC, VERSION, self.periods, self.loads, self.checkpoint_every, self.crc,
                             self.output_bytes, self.flags, 0, self.name.encode())
        return header + self.init_bytes + bytes(self.records) + TAG_END


# ---------------------------------------------------------------------------------------------- reading
@dataclass(frozen=True)
class VectorInfo:
    name: str
    periods: int
    loads: int
    checkpoint_every: int
    output_crc: int
    output_bytes: int
    flags: int
    duration: float          #: [s] from the first period's time to the last's
    stance_loads: int
    swing_loads: int


def _records(data: bytes):
    """(tag, payload offset) of each record after the init, the end record last; the framing checked."""
    pos = HEADER.size + INIT_SIZE
    while True:
        tag = data[pos:pos + 1]
        if tag == TAG_END:
            if pos + 1 != len(data):
                raise ValueError(f"{len(data) - pos - 1} bytes after the end record")
            yield tag, pos + 1
            return
        if tag not in RECORD_SIZE:
            raise ValueError(f"bad record tag {tag!r} at byte {pos}")
        yield tag, pos + 1
        pos += 1 + RECORD_SIZE[tag]


def info(data: bytes) -> VectorInfo:
    """What a plain vector's header says, its records' framing and counts checked."""
    magic, version, periods, loads, every, crc, nbytes, flags, _, name = HEADER.unpack_from(data, 0)
    if magic != MAGIC or version != VERSION:
        raise ValueError(f"not a servo vector (magic {magic!r}, version {version})")
    counts = dict.fromkeys(RECORD_SIZE, 0)
    times = []
    for tag, pos in _records(data):
        if tag == TAG_PERIOD:
            times.append(struct.unpack_from("<d", data, pos)[0])
        if tag != TAG_END:
            counts[tag] += 1
    if counts[TAG_PERIOD] != periods or counts[TAG_COMMAND] != periods or \
            counts[TAG_STANCE] + counts[TAG_SWING] != loads:
        raise ValueError("the header's counts disagree with the records")
    return VectorInfo(name.rstrip(b"\0").decode(), periods, loads, every, crc, nbytes, flags,
                      times[-1] - times[0] if times else 0.0, counts[TAG_STANCE], counts[TAG_SWING])


def read(path) -> bytes:
    """A vector's plain bytes (a stored .svec.xz decoded)."""
    data = Path(path).read_bytes()
    return decode(data) if str(path).endswith(".xz") else data


def expand(src, dst) -> Path:
    """Write the plain form of a vector file (what the C replay reads) to dst; returns dst."""
    dst = Path(dst)
    dst.parent.mkdir(parents=True, exist_ok=True)
    data = read(src)
    if not dst.is_file() or dst.read_bytes() != data:
        dst.write_bytes(data)
    return dst


def stored_vectors(directory=None) -> list:
    """The stored vector files, by name."""
    directory = source_dir() if directory is None else Path(directory)
    return sorted(directory.glob(f"*{SUFFIX}"))


# ---------------------------------------------------------------------------------------------- replay
def replay(data: bytes, periods: Optional[int] = None, name: Optional[str] = None) -> bytes:
    """The vector the servo of the host library (through ctypes, as the sim calls it) writes over a
    vector's calls: equal to ``data`` byte for byte when the library computes what was recorded. With
    ``periods``, only the first that many periods (a shorter vector, its CRCs its own)."""
    lib = fw.load()
    header = HEADER.unpack_from(data, 0)
    pos = HEADER.size
    config = fw.ServoConfigC.from_buffer_copy(data, pos)
    input_ = fw.ServoInputC.from_buffer_copy(data, pos + 80)
    stance = (fw.StancePlanC * 2).from_buffer_copy(data, pos + 136)
    swing = (fw.SwingPlanC * 2).from_buffer_copy(data, pos + 344)
    state = ctypes.create_string_buffer(fw.servo_size(lib))
    writer = VectorWriter(name if name is not None else header[-1].rstrip(b"\0").decode(), header[4])
    writer.init(config, input_, stance, swing,
                lib.lls_servo_init(state, ctypes.byref(config), ctypes.byref(input_), stance, swing))
    events, setpoints, sample = (fw.LegEventC * 2)(), (fw.JointSetpointC * 4)(), fw.ServoInputC()
    for tag, pos in _records(data):
        if tag == TAG_END or (tag == TAG_PERIOD and periods is not None and writer.periods >= periods):
            break
        if tag == TAG_PERIOD:
            ctypes.memmove(ctypes.addressof(sample), data[pos:pos + 56], 56)
            writer.period(sample, events, lib.lls_servo_sense(state, ctypes.byref(sample), events))
        elif tag in (TAG_STANCE, TAG_SWING):
            time = struct.unpack_from("<d", data, pos)[0]
            if tag == TAG_STANCE:
                plan = fw.StancePlanC.from_buffer_copy(data, pos + 8)
                verdict = lib.lls_servo_load_stance(state, ctypes.byref(plan), time)
            else:
                plan = fw.SwingPlanC.from_buffer_copy(data, pos + 8)
                verdict = lib.lls_servo_load_swing(state, ctypes.byref(plan), time)
            writer.load(plan, time, verdict)
        elif tag == TAG_COMMAND:
            lib.lls_servo_command(state, sample.time, setpoints)
            writer.command(sample.time, setpoints)
    return writer.finish(lib.lls_servo_get_counters(state).contents)


# ---------------------------------------------------------------------------------------------- storage
STORED_MAGIC = b"LLSSVZ01"
STORED_HEADER = struct.Struct("<8sI4dI")
_ESCAPE = -(2**31)


def _input_dtype():
    import numpy as np
    return np.dtype({"names": ["time", "position", "flags", "pad", "yaw_rate"],
                     "formats": ["<f8", ("<f8", 4), ("u1", 3), ("u1", 5), "<f8"],
                     "offsets": [0, 8, 40, 43, 48], "itemsize": 56})


def _split(data: bytes) -> Tuple[bytes, bytes]:
    """(the vector without its 'P' records' payloads, the payloads in order)."""
    skeleton, inputs = bytearray(data[:HEADER.size + INIT_SIZE]), bytearray()
    for tag, pos in _records(data):
        skeleton += tag
        if tag != TAG_END:
            (inputs if tag == TAG_PERIOD else skeleton).extend(data[pos:pos + RECORD_SIZE[tag]])
    return bytes(skeleton), bytes(inputs)


def _join(skeleton: bytes, inputs: bytes) -> bytes:
    pos = HEADER.size + INIT_SIZE
    out, k = bytearray(skeleton[:pos]), 0
    while True:
        tag = skeleton[pos:pos + 1]
        pos += 1
        out += tag
        if tag == TAG_END:
            return bytes(out)
        if tag == TAG_PERIOD:
            out += inputs[56 * k:56 * k + 56]
            k += 1
        else:
            out += skeleton[pos:pos + RECORD_SIZE[tag]]
            pos += RECORD_SIZE[tag]


def encode(data: bytes, resolution: Optional[Tuple[float, ...]] = None) -> bytes:
    """The stored form of a plain vector. With the plant's four encoder resolutions [rad]: xz of
    ``STORED_MAGIC, uint32 periods, double resolution[4], uint32 len(skeleton)``, the skeleton (the
    vector without the 'P' payloads), then the n period samples by column: int64 time bit-pattern
    differences (n), the bytes contact[0], contact[1], has_yaw_rate (3n), per joint int32 encoder-count
    differences mod 2^32 (4 x n; the angle is count x resolution exactly, or the count is -2^31 and the
    angle is in the escapes), uint32 m and the m escaped angles' doubles (joint-major), the yaw rates'
    doubles (n). Without resolutions: xz of the plain vector. Checked to decode to ``data``."""
    import numpy as np

    if resolution is None:
        stored = lzma.compress(data, preset=9 | lzma.PRESET_EXTREME)
    else:
        skeleton, inputs = _split(data)
        a = np.frombuffer(inputs, dtype=_input_dtype())
        if a["pad"].any():
            raise ValueError("a sample's padding bytes are not zero")
        r = np.asarray(resolution, dtype=np.float64)
        q = a["position"]
        counts = np.clip(np.nan_to_num(np.rint(q / r)), -(2**31 - 1), 2**31 - 1).astype(np.int64)
        # exact: the count's angle, as decode computes it, has the angle's bits (-0.0 has not: 0 x r is +0.0)
        exact = (counts.astype(np.float64) * r).view(np.uint64) == q.view(np.uint64)
        counts = np.where(exact, counts, _ESCAPE).T
        parts = [STORED_HEADER.pack(STORED_MAGIC, len(a), *r.tolist(), len(skeleton)), skeleton,
                 np.diff(a["time"].view(np.int64), prepend=np.int64(0)).astype("<i8").tobytes(),
                 np.ascontiguousarray(a["flags"]).tobytes(),
                 np.diff(counts, axis=1, prepend=0).astype("<i4").tobytes(),      # wraps mod 2^32
                 struct.pack("<I", int((~exact).sum())), q.T[~exact.T].astype("<f8").tobytes(),
                 a["yaw_rate"].astype("<f8").tobytes()]
        stored = lzma.compress(b"".join(parts), preset=9 | lzma.PRESET_EXTREME)
    if decode(stored) != data:
        raise AssertionError("the stored form does not decode to the vector")
    return stored


def decode(stored: bytes) -> bytes:
    """The plain vector of a stored one (either form of :func:`encode`)."""
    import numpy as np

    raw = lzma.decompress(stored)
    if raw[:8] == MAGIC:
        return raw
    magic, n, r0, r1, r2, r3, skeleton_size = STORED_HEADER.unpack_from(raw, 0)
    if magic != STORED_MAGIC:
        raise ValueError(f"not a stored servo vector (magic {magic!r})")
    pos = STORED_HEADER.size + skeleton_size
    skeleton = raw[STORED_HEADER.size:pos]

    def take(dtype, count):
        nonlocal pos
        column = np.frombuffer(raw, dtype=dtype, count=count, offset=pos)
        pos += column.nbytes
        return column

    a = np.zeros(n, dtype=_input_dtype())
    a["time"] = np.cumsum(take("<i8", n), dtype=np.int64).view(np.float64)
    a["flags"] = take("u1", 3 * n).reshape(n, 3)
    counts = np.cumsum(take("<i4", 4 * n).reshape(4, n), axis=1, dtype=np.int32)      # wraps as encode's did
    m = int(take("<u4", 1)[0])
    escaped = take("<f8", m)
    a["yaw_rate"] = take("<f8", n)
    if pos != len(raw):
        raise ValueError("trailing bytes in a stored servo vector")
    q = counts.astype(np.float64) * np.array([[r0], [r1], [r2], [r3]])
    q[counts == _ESCAPE] = escaped
    a["position"] = q.T
    return _join(skeleton, a.tobytes())


def write_stored(name: str, data: bytes, out_dir, resolution: Optional[Tuple[float, ...]] = None) -> Path:
    """Store a vector as out_dir/<name>.svec.xz (:func:`encode`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}{SUFFIX}"
    path.write_bytes(encode(data, resolution))
    return path


# ---------------------------------------------------------------------------------------------- recording
class _Recording:
    """The writer the recording backend of the run under way records into (one recording at a time)."""
    writer: Optional[VectorWriter] = None
    backends: list = []


def _recording_backend_class():
    from lls_control.leg_plans import StancePlan
    from lls_sim.mujoco_model.mujoco_backend import MujocoBackend

    from lls_board.leg_servo import config_struct, leg_events, stance_struct, swing_struct

    class _RecordingBackend(MujocoBackend):
        """The MuJoCo backend recording every call to its servo (the module's docstring)."""

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            writer = _Recording.writer
            if writer is None or _Recording.backends:
                raise RuntimeError("a recording backend outside record(), or a second one in a run")
            _Recording.backends.append(self)
            self._writer, self._fw, self._servo_input = writer, fw.load(), fw.ServoInputC()
            servo = self.servo
            # lls_servo_init's arguments: GaitServo's config and sample (nothing has sensed since) and the
            # step-0 plans (the servo holds copies of them); its verdict was LOADED, else GaitServo raises.
            stance = [self._fw.lls_servo_stance_plan(servo._state, i).contents for i in range(2)]
            swing = [self._fw.lls_servo_swing_plan(servo._state, i).contents for i in range(2)]
            writer.init(config_struct(servo.config), servo._input, stance, swing, 0)

            def offer(plan, time, _offer=servo.offer):
                verdict = _offer(plan, time)
                writer.load(stance_struct(plan) if isinstance(plan, StancePlan) else swing_struct(plan), time,
                            verdict)
                return verdict

            servo.offer = offer           # GaitServo.load calls self.offer

        def begin_period(self):
            """lls_loop_begin's two calls, made from here so that the sample is seen."""
            loop = self._loop
            while not self._lib.lls_plant_servo_input(loop.plant, ctypes.byref(self._servo_input)):
                self.sim.refill_gyro()
            loop.n_events = self._fw.lls_servo_sense(loop.servo, ctypes.byref(self._servo_input), loop.events)
            loop.begun, loop.begun_time = 1, self._servo_input.time
            self._writer.period(self._servo_input, loop.events, loop.n_events)
            events = leg_events(loop.events, loop.n_events)
            self._events.extend(events)
            return events

        def end_period(self):
            time = self._loop.begun_time
            super().end_period()              # the plans' loads, lls_loop_finish (command, step)
            self._writer.command(time, self._loop.plant.contents.setpoint)

        def run_periods(self, count):
            """Period by period from Python (SteppedBackend's run_periods, not C's), each one recorded."""
            return super(MujocoBackend, self).run_periods(count)

    return _RecordingBackend


def _run(kind: str, value: float, duration: float):
    """The run of a vector, by lls_sim's own entry points: its RunResult."""
    from lls_sim.mujoco_model import climb, runner

    if kind == "level":
        return runner.run(runner.RunConfig(speed=value, duration=duration))
    if kind == "climb":
        return climb._trial_run(climb.ClimbTrial(value, design="climbing", duration=duration))[1]
    raise ValueError(f"unknown vector kind {kind!r}")


def record(name: str, kind: str, value: float, duration: float) -> Tuple[bytes, object, Tuple[float, ...]]:
    """(the plain vector, the RunResult, the plant's four encoder resolutions [rad]) of one run of
    :data:`VECTORS`' kind, every call to the servo recorded."""
    from lls_sim.mujoco_model import sim_loop

    cls = _recording_backend_class()
    saved = sim_loop.MujocoBackend
    _Recording.writer, _Recording.backends = VectorWriter(name), []
    sim_loop.MujocoBackend = cls
    try:
        result = _run(kind, value, duration)
        if len(_Recording.backends) != 1:
            raise RuntimeError(f"expected one sim loop in the run, got {len(_Recording.backends)}")
        backend = _Recording.backends[0]
        counters = backend._fw.lls_servo_get_counters(backend.servo._state).contents
        resolution = tuple(backend._loop.plant.contents.config.encoder_resolution)
        return _Recording.writer.finish(counters), result, resolution
    finally:
        sim_loop.MujocoBackend = saved
        _Recording.writer, _Recording.backends = None, []


def check_recorder(kind: str = "level", value: float = 1.0, duration: float = 1.0) -> None:
    """The recorded run is the plain run: the same events and the same log (trajectory, joint angles,
    torques, references), bit for bit; AssertionError otherwise."""
    import numpy as np

    plain = _run(kind, value, duration)
    _, recorded, _ = record("check", kind, value, duration)
    assert recorded.events == plain.events, "the recorded run's events differ from the plain run's"
    assert recorded.log.keys() == plain.log.keys()
    for key, values in plain.log.items():
        assert np.array_equal(recorded.log[key], values, equal_nan=True), \
            f"the recorded run's {key} differs from the plain run's"


# ---------------------------------------------------------------------------------------------- CLI
def _describe(path: Path, data: bytes) -> str:
    v = info(data)
    same = replay(data) == data
    return (f"{path}: {v.name}: {v.periods} periods ({v.duration:.3f} s), {v.loads} loads ({v.stance_loads} "
            f"stance, {v.swing_loads} swing), reset profile {'hermite' if v.flags & FLAG_HERMITE else 'ramp-hold'}, "
            f"output {v.output_bytes} B CRC 0x{v.output_crc:08x}; the host library's replay "
            f"{'is the same' if same else 'DIFFERS'}; {len(data)} B plain, {path.stat().st_size} B stored")


def _main(argv: Optional[Iterable[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m lls_sim.board.servo_vectors", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="run the MuJoCo loop and store the vectors (all of VECTORS by default)")
    rec.add_argument("--out", type=Path, default=None, help="directory (default: firmware/test/vectors)")
    rec.add_argument("--only", nargs="+", choices=sorted(VECTORS), help="these vectors only")
    rec.add_argument("--duration", type=float, default=None, help="each vector's duration [s] (default: 20)")
    rec.add_argument("--check", action="store_true", help="first check the recorder against a plain run")
    show = sub.add_parser("info", help="describe vector files (stored or plain)")
    show.add_argument("files", nargs="+", type=Path)
    args = ap.parse_args(argv)
    if args.command == "info":
        for path in args.files:
            print(_describe(path, read(path)))
        return 0
    if args.check:
        check_recorder()
        print("recorder check: the recorded run is the plain run (events and log, bit for bit)")
    out = args.out if args.out is not None else source_dir()
    for name in args.only or sorted(VECTORS):
        kind, value, duration = VECTORS[name]
        data, result, resolution = record(name, kind, value, args.duration or duration)
        if replay(data) != data:
            raise SystemExit(f"{name}: the host library's replay differs from the run (not deterministic?)")
        path = write_stored(name, data, out, resolution)
        fell = f"FELL at {result.log['t'][-1]:.2f} s ({result.failure})" if result.failed else "no fall"
        print(f"{path}: {info(data).periods} periods, {len(result.events)} events, {fell}; CRC "
              f"0x{info(data).output_crc:08x}; {len(data)} B plain, {path.stat().st_size} B stored", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(_main())
