"""The iRobot Create 2 Open Interface: command encoding, sensor decoding, stream frames, odometry.

The Create 2 Open Interface (OI) specification (iRobot, "Create 2 Open Interface (OI)
Specification based on the iRobot Roomba 600", 2016) defines a byte protocol over a
115200-baud serial port. A command is an opcode byte followed by its data bytes; 16-bit
values are sent high byte first (big-endian), two's complement where signed. The opcodes
used here:

===========================  ======  =======================================
command                      opcode  data bytes
===========================  ======  =======================================
Start                        128     —
Safe                         131     —
Full                         132     —
Drive                        137     velocity (mm/s), radius (mm), 2 + 2
Drive Direct                 145     right, then left velocity (mm/s), 2 + 2
Sensors                      142     packet id
Query List                   149     n, then n packet ids
Stream                       148     n, then n packet ids
Pause/Resume Stream          150     0 = pause, 1 = resume
Stop                         173     —
===========================  ======  =======================================

After Stream the robot sends one frame every 15 ms::

    19 · n-bytes · id₁ · data₁ · id₂ · data₂ · … · checksum

``n-bytes`` counts the ids and data bytes between itself and the checksum; the checksum makes
the low byte of the sum of every byte of the frame, header and checksum included, zero.

>>> encode_drive_direct(200, -200).hex(" ")
'91 ff 38 00 c8'
>>> encode_stream([7, 43, 44]).hex(" ")
'94 03 07 2b 2c'
>>> frame = encode_stream_frame([43, 44], {43: 1000, 44: -2})
>>> frame.hex(" ")
'13 06 2b 03 e8 2c ff fe a8'
>>> StreamParser([43, 44]).feed(frame)
[{43: 1000, 44: -2}]
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from feeler._validation import check_real
from feeler.body import diff_drive_step_scalar
from feeler.errors import DataError, ParameterError

__all__ = [
    "BAUD_RATE",
    "COUNTS_PER_REV",
    "MAX_WHEEL_SPEED_MM_S",
    "PACKETS",
    "RADIUS_SPIN_CCW",
    "RADIUS_SPIN_CW",
    "RADIUS_STRAIGHT",
    "STREAM_HEADER",
    "STREAM_PERIOD_S",
    "WHEEL_BASE_M",
    "WHEEL_DIAMETER_M",
    "EncoderOdometry",
    "Opcode",
    "PacketSpec",
    "StreamParser",
    "checksum",
    "decode_bumps_wheel_drops",
    "decode_values",
    "encode_drive",
    "encode_drive_direct",
    "encode_full",
    "encode_pause_resume_stream",
    "encode_query_list",
    "encode_safe",
    "encode_sensors",
    "encode_start",
    "encode_stop",
    "encode_stream",
    "encode_stream_frame",
    "encode_values",
    "frame_length",
    "metres_per_count",
    "wrap_int16",
]

BAUD_RATE = 115200
"""The OI's default serial rate, baud (8 data bits, no parity, 1 stop bit)."""
STREAM_PERIOD_S = 0.015
"""The robot sends one stream frame every 15 ms."""
STREAM_HEADER = 19
"""First byte of every stream frame."""
MAX_WHEEL_SPEED_MM_S = 500
"""Drive and Drive Direct accept wheel velocities in [-500, 500] mm/s."""
COUNTS_PER_REV = 508.8
"""Encoder counts per wheel revolution (OI, packets 43/44)."""
WHEEL_DIAMETER_M = 0.072
"""Wheel diameter, m (OI: 72.0 mm)."""
WHEEL_BASE_M = 0.235
"""Distance between the wheels, m (OI: 235 mm)."""
RADIUS_STRAIGHT = 0x8000
"""Drive radius meaning "straight" (the OI also accepts 0x7FFF)."""
RADIUS_SPIN_CW = -1
"""Drive radius meaning "turn in place clockwise"."""
RADIUS_SPIN_CCW = 1
"""Drive radius meaning "turn in place counter-clockwise"."""


class Opcode:
    """The OI opcodes feeler sends (see the module docstring)."""

    START = 128
    SAFE = 131
    FULL = 132
    DRIVE = 137
    SENSORS = 142
    DRIVE_DIRECT = 145
    STREAM = 148
    QUERY_LIST = 149
    PAUSE_RESUME_STREAM = 150
    STOP = 173


@dataclass(frozen=True)
class PacketSpec:
    """One sensor packet of the OI: its data size in bytes and whether it is signed."""

    name: str
    size: int
    signed: bool = False


def _packet_table() -> dict[int, PacketSpec]:
    one_byte = {
        7: "bumps_wheel_drops", 8: "wall", 9: "cliff_left", 10: "cliff_front_left",
        11: "cliff_front_right", 12: "cliff_right", 13: "virtual_wall", 14: "wheel_overcurrents",
        15: "dirt_detect", 16: "unused_16", 17: "ir_omni", 18: "buttons", 21: "charging_state",
        32: "unused_32", 34: "charging_sources", 35: "oi_mode", 36: "song_number",
        37: "song_playing", 38: "stream_packets", 45: "light_bumper", 52: "ir_left",
        53: "ir_right", 58: "stasis",
    }
    two_byte = {
        22: "voltage_mv", 25: "battery_charge_mah", 26: "battery_capacity_mah",
        27: "wall_signal", 28: "cliff_left_signal", 29: "cliff_front_left_signal",
        30: "cliff_front_right_signal", 31: "cliff_right_signal", 33: "unused_33",
        46: "light_bump_left", 47: "light_bump_front_left", 48: "light_bump_center_left",
        49: "light_bump_center_right", 50: "light_bump_front_right", 51: "light_bump_right",
    }
    signed_two = {
        19: "distance_mm", 20: "angle_deg", 23: "current_ma", 39: "requested_velocity_mm_s",
        40: "requested_radius_mm", 41: "requested_right_velocity_mm_s",
        42: "requested_left_velocity_mm_s", 43: "left_encoder_counts",
        44: "right_encoder_counts", 54: "left_motor_current_ma", 55: "right_motor_current_ma",
        56: "main_brush_current_ma", 57: "side_brush_current_ma",
    }
    table = {i: PacketSpec(n, 1) for i, n in one_byte.items()}
    table[24] = PacketSpec("temperature_c", 1, signed=True)
    table.update({i: PacketSpec(n, 2) for i, n in two_byte.items()})
    table.update({i: PacketSpec(n, 2, signed=True) for i, n in signed_two.items()})
    return dict(sorted(table.items()))


PACKETS: Mapping[int, PacketSpec] = _packet_table()
"""The single sensor packets 7–58 of the Create 2 OI (group packets 0–6 and 100–107 are not
supported). Packets 43/44, the encoder counts, are signed 16-bit counters that roll over
from 32767 to -32768 and back, as the OI's description of them says."""


# ---------------------------------------------------------------------------- encoding


def wrap_int16(value: int) -> int:
    """An integer reduced to a signed 16-bit value in ``[-32768, 32767]`` (two's complement).

    >>> wrap_int16(32768), wrap_int16(-32769), wrap_int16(65535)
    (-32768, 32767, -1)
    """
    return (int(value) + 0x8000) % 0x10000 - 0x8000


def _int16(value: int) -> bytes:
    return (int(value) & 0xFFFF).to_bytes(2, "big")


def _velocity(name: str, value: float) -> int:
    v = check_real(name, value, low=-MAX_WHEEL_SPEED_MM_S, high=MAX_WHEEL_SPEED_MM_S)
    return round(v)


def encode_start() -> bytes:
    """Start (128): open the OI; the robot enters Passive mode."""
    return bytes([Opcode.START])


def encode_safe() -> bytes:
    """Safe (131): full control, but cliffs, wheel drops and the charger stop the motors."""
    return bytes([Opcode.SAFE])


def encode_full() -> bytes:
    """Full (132): full control with every safety feature off."""
    return bytes([Opcode.FULL])


def encode_stop() -> bytes:
    """Stop (173): close the OI; streams stop and the robot ignores further commands."""
    return bytes([Opcode.STOP])


def encode_drive_direct(left_mm_s: float, right_mm_s: float) -> bytes:
    """Drive Direct (145): each wheel's velocity, mm/s, positive forward.

    The OI sends the *right* wheel first: ``145 · right (int16) · left (int16)``.

    Parameters
    ----------
    left_mm_s, right_mm_s : float
        Wheel velocities in [-500, 500] mm/s; rounded to the nearest integer.

    Returns
    -------
    bytes
        Five bytes.

    Raises
    ------
    ParameterError
        If a velocity is not a finite number in [-500, 500] mm/s (the error names it).

    Examples
    --------
    >>> encode_drive_direct(-1, 500).hex(" ")
    '91 01 f4 ff ff'
    """
    left = _velocity("left_mm_s", left_mm_s)
    right = _velocity("right_mm_s", right_mm_s)
    return bytes([Opcode.DRIVE_DIRECT]) + _int16(right) + _int16(left)


def encode_drive(velocity_mm_s: float, radius_mm: int) -> bytes:
    """Drive (137): a forward velocity along a circle of the given radius.

    Parameters
    ----------
    velocity_mm_s : float
        Average velocity in [-500, 500] mm/s.
    radius_mm : int
        Turn radius in [-2000, 2000] mm, positive to the left, or one of
        :data:`RADIUS_STRAIGHT` (``0x8000``, also ``0x7FFF``), :data:`RADIUS_SPIN_CW` (-1) and
        :data:`RADIUS_SPIN_CCW` (1).

    Examples
    --------
    >>> encode_drive(-200, 500).hex(" ")
    '89 ff 38 01 f4'
    >>> encode_drive(100, RADIUS_STRAIGHT).hex(" ")
    '89 00 64 80 00'
    """
    velocity = _velocity("velocity_mm_s", velocity_mm_s)
    ok = isinstance(radius_mm, numbers.Integral) and not isinstance(radius_mm, bool)
    if not ok or not (-2000 <= radius_mm <= 2000 or radius_mm in (0x8000, 0x7FFF)):
        raise ParameterError(
            "radius_mm must be an integer in [-2000, 2000] or 0x8000/0x7FFF (straight), "
            f"got {radius_mm!r}"
        )
    return bytes([Opcode.DRIVE]) + _int16(velocity) + _int16(radius_mm)


def _packet_ids(packet_ids: Iterable[int], *, allow_empty: bool = False) -> list[int]:
    try:
        ids = list(packet_ids)
    except TypeError:
        raise ParameterError(
            f"packet_ids must be a sequence of packet ids, got {packet_ids!r}"
        ) from None
    if not ids and not allow_empty:
        raise ParameterError("packet_ids must name at least one packet, got none")
    if len(ids) > 255:
        raise ParameterError(f"packet_ids can name at most 255 packets, got {len(ids)}")
    for i in ids:
        if isinstance(i, bool) or not isinstance(i, numbers.Integral) or int(i) not in PACKETS:
            raise ParameterError(
                f"packet_ids must be single sensor packets {min(PACKETS)}–{max(PACKETS)}, "
                f"got {i!r}"
            )
    return [int(i) for i in ids]


def encode_sensors(packet_id: int) -> bytes:
    """Sensors (142): ask once for one packet; the robot replies with its data bytes only.

    >>> encode_sensors(7).hex(" ")
    '8e 07'
    """
    return bytes([Opcode.SENSORS, *_packet_ids([packet_id])])


def encode_query_list(packet_ids: Sequence[int]) -> bytes:
    """Query List (149): ask once for several packets; the reply is their data, in order.

    >>> encode_query_list([43, 44]).hex(" ")
    '95 02 2b 2c'
    """
    ids = _packet_ids(packet_ids)
    return bytes([Opcode.QUERY_LIST, len(ids), *ids])


def encode_stream(packet_ids: Sequence[int]) -> bytes:
    """Stream (148): start a stream of frames of these packets, one frame every 15 ms.

    Parameters
    ----------
    packet_ids : sequence of int
        Single packet ids (7–58), in the order they are to appear in every frame.

    Returns
    -------
    bytes
        ``148 · n · id₁ … idₙ``.

    Raises
    ------
    ParameterError
        If ``packet_ids`` is empty, too long or names an unknown or group packet.
    """
    ids = _packet_ids(packet_ids)
    return bytes([Opcode.STREAM, len(ids), *ids])


def encode_pause_resume_stream(resume: bool) -> bytes:
    """Pause/Resume Stream (150): 0 pauses the stream, 1 resumes it.

    >>> encode_pause_resume_stream(False).hex(" ")
    '96 00'
    """
    return bytes([Opcode.PAUSE_RESUME_STREAM, 1 if resume else 0])


def encode_values(packet_ids: Sequence[int], values: Mapping[int, int]) -> bytes:
    """The data bytes of packets, in order, as a Query List reply carries them.

    Raises
    ------
    ParameterError
        If a value is missing or does not fit its packet's size and signedness.
    """
    out = bytearray()
    for i in _packet_ids(packet_ids):
        spec = PACKETS[i]
        value = values.get(i) if isinstance(values, Mapping) else None
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ParameterError(f"values[{i}] ({spec.name}) must be an integer, got {value!r}")
        bits = 8 * spec.size
        low, high = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if spec.signed else (0, (1 << bits) - 1)
        if not low <= value <= high:
            raise ParameterError(
                f"values[{i}] ({spec.name}) must be in [{low}, {high}], got {value}"
            )
        out += int(value).to_bytes(spec.size, "big", signed=spec.signed)
    return bytes(out)


def decode_values(packet_ids: Sequence[int], data: bytes) -> dict[int, int]:
    """Decode the data bytes of a Sensors or Query List reply (no ids, no checksum).

    Raises
    ------
    DataError
        If ``data`` is not exactly as long as the packets need.

    Examples
    --------
    >>> decode_values([7, 43], bytes([0b11, 0xFF, 0xFE]))
    {7: 3, 43: -2}
    """
    ids = _packet_ids(packet_ids)
    need = sum(PACKETS[i].size for i in ids)
    if len(data) != need:
        raise DataError(f"sensor reply for packets {ids}: expected {need} bytes, found {len(data)}")
    out, at = {}, 0
    for i in ids:
        spec = PACKETS[i]
        out[i] = int.from_bytes(data[at:at + spec.size], "big", signed=spec.signed)
        at += spec.size
    return out


def checksum(body: bytes) -> int:
    """The byte that makes the low byte of ``sum(body) + checksum`` zero.

    >>> checksum(bytes([19, 2, 7, 0]))
    228
    """
    return (-sum(body)) & 0xFF


def frame_length(packet_ids: Sequence[int]) -> int:
    """Bytes in one stream frame of these packets: header, n-bytes, ids, data and checksum."""
    ids = _packet_ids(packet_ids)
    return 3 + len(ids) + sum(PACKETS[i].size for i in ids)


def encode_stream_frame(packet_ids: Sequence[int], values: Mapping[int, int]) -> bytes:
    """One stream frame as the robot sends it (the simulated Create 2 and the tests use this).

    Returns
    -------
    bytes
        ``19 · n-bytes · (id, data)… · checksum``.
    """
    ids = _packet_ids(packet_ids)
    body = bytearray([STREAM_HEADER, frame_length(ids) - 3])
    for i in ids:
        body.append(i)
        body += encode_values([i], values)
    body.append(checksum(body))
    return bytes(body)


def decode_bumps_wheel_drops(value: int) -> dict[str, bool]:
    """Packet 7 as named flags (bit 0 bump right, 1 bump left, 2 wheel drop right, 3 left).

    >>> decode_bumps_wheel_drops(0b0110)
    {'bump_right': False, 'bump_left': True, 'wheel_drop_right': True, 'wheel_drop_left': False}
    """
    v = int(value)
    return {
        "bump_right": bool(v & 1), "bump_left": bool(v & 2),
        "wheel_drop_right": bool(v & 4), "wheel_drop_left": bool(v & 8),
    }


# ---------------------------------------------------------------------------- stream parser


class StreamParser:
    """Split a byte stream from the Stream command into frames, dropping corrupt ones.

    The parser knows the packet ids the stream was asked for, so it knows each frame's exact
    length and where every id byte sits. A frame is accepted only when its header is 19, its
    n-bytes and id bytes are the requested ones, and its checksum holds. Otherwise the parser
    resynchronises: it moves one byte past the rejected header and searches for the next 19.
    The result depends only on the bytes, never on how they were split into chunks.

    The OI's 8-bit checksum catches every error confined to one byte. Errors spread over
    several bytes (a truncated frame joined to the start of the next one, a span of a frame
    sent twice) pass the checksum about once in 256 times *if* they also keep every id byte
    in place, which the layout check makes rare: measured, about one rogue frame per 2,400
    corrupted ones. With ``confirm=True`` a frame is accepted only once the next frame's
    header and n-bytes follow it; that rejected every rogue frame in the same measurement,
    at the price of one stream period of delay and of the frames whose successor is
    corrupted (counted in ``unconfirmed``).

    Parameters
    ----------
    packet_ids : sequence of int
        The packet ids given to the Stream command, in order.
    confirm : bool
        Accept a frame only when the next frame's first two bytes follow it.

    Attributes
    ----------
    frames : int
        Frames accepted.
    bad_checksums : int
        Candidate frames with the right header, length and ids whose checksum failed.
    resyncs : int
        Times the parser had to skip bytes to find the next frame (one per run of skipped
        bytes, whatever its length).
    skipped_bytes : int
        Bytes discarded while resynchronising.
    unconfirmed : int
        Frames that passed the checksum but were not followed by a frame start (only with
        ``confirm=True``).

    Examples
    --------
    >>> p = StreamParser([7])
    >>> good = encode_stream_frame([7], {7: 1})
    >>> bad = bytearray(good); bad[3] ^= 0xFF
    >>> p.feed(good + b"\\x00" + bytes(bad) + good[:2]), p.feed(good[2:])
    ([{7: 1}], [{7: 1}])
    >>> p.frames, p.bad_checksums, p.resyncs, p.skipped_bytes
    (2, 1, 1, 6)
    """

    def __init__(self, packet_ids: Sequence[int], *, confirm: bool = False) -> None:
        self.packet_ids = tuple(_packet_ids(packet_ids))
        self.confirm = bool(confirm)
        self.frame_length = frame_length(self.packet_ids)
        # (offset in the frame, expected byte) for the n-bytes and every id byte
        layout, at = [(1, self.frame_length - 3)], 2
        for i in self.packet_ids:
            layout.append((at, i))
            at += 1 + PACKETS[i].size
        self._layout = tuple(layout)
        self._slices = []
        at = 2
        for i in self.packet_ids:
            spec = PACKETS[i]
            self._slices.append((i, at + 1, at + 1 + spec.size, spec.signed))
            at += 1 + spec.size
        self._buffer = bytearray()
        self._skipping = False  # inside a run of skipped bytes (counted once)
        self.frames = 0
        self.bad_checksums = 0
        self.resyncs = 0
        self.skipped_bytes = 0
        self.unconfirmed = 0

    def reset(self) -> None:
        """Forget buffered bytes (the counters are kept)."""
        self._buffer.clear()
        self._skipping = False

    def _skip(self, n: int) -> None:
        if n <= 0:
            return
        self.skipped_bytes += n
        if not self._skipping:
            self.resyncs += 1
            self._skipping = True

    def feed(self, data: bytes) -> list[dict[int, int]]:
        """Add received bytes; return the values of every frame completed and accepted.

        Parameters
        ----------
        data : bytes
            Any number of bytes, split anywhere.

        Returns
        -------
        list of dict
            One ``{packet id: value}`` per accepted frame, in order, signed where the OI says so.
        """
        buf = self._buffer
        buf += data
        out: list[dict[int, int]] = []
        n = self.frame_length
        pos = 0
        while True:
            start = buf.find(STREAM_HEADER, pos)
            if start < 0:
                self._skip(len(buf) - pos)
                pos = len(buf)
                break
            self._skip(start - pos)
            pos = start
            if len(buf) - start < n:
                break
            if all(buf[start + k] == b for k, b in self._layout):
                good = sum(buf[start:start + n]) & 0xFF == 0
                if good and self.confirm:
                    if len(buf) - start < n + 2:
                        break
                    if buf[start + n] != STREAM_HEADER or buf[start + n + 1] != n - 3:
                        self.unconfirmed += 1
                        good = False
                elif not good:
                    self.bad_checksums += 1
                if good:
                    out.append({
                        i: int.from_bytes(buf[start + a:start + b], "big", signed=s)
                        for i, a, b, s in self._slices
                    })
                    self.frames += 1
                    self._skipping = False
                    pos = start + n
                    continue
            self._skip(1)
            pos = start + 1
        del buf[:pos]
        return out


# ---------------------------------------------------------------------------- odometry


def metres_per_count() -> float:
    """Wheel travel per encoder count, m: ``π · 0.072 / 508.8`` ≈ 0.4446 mm."""
    return math.pi * WHEEL_DIAMETER_M / COUNTS_PER_REV


class EncoderOdometry:
    """Differential-drive odometry from the Create 2's wheel encoder counts (packets 43/44).

    Each call to :meth:`update` takes the latest cumulative counts. The change since the
    previous call is taken modulo 2¹⁶ into [-32768, 32767], so the counters may wrap either
    way (and unsigned readings work as well as signed ones). With wheel travels
    ``d_l = Δc_l · πD/508.8`` and ``d_r`` alike, the robot moved ``Δs = (d_l + d_r)/2`` along an
    arc turning ``Δθ = (d_r − d_l)/b`` (D = 72 mm, b = 235 mm); the arc is integrated exactly
    (:func:`feeler.body.diff_drive_step_scalar`). The encoders are used rather than
    the OI's distance and angle packets (19/20), which are rounded per request and drift.

    Examples
    --------
    >>> odo = EncoderOdometry()
    >>> odo.update(32000, 32000)
    (0.0, 0.0, 0.0)
    >>> dx, dy, dth = odo.update(-32000, -32000)  # 1536 counts forward, wrapped
    >>> round(dx, 6), dy, dth
    (0.682852, 0.0, 0.0)
    """

    def __init__(self) -> None:
        self._last: tuple[int, int] | None = None

    def reset(self) -> None:
        """Forget the reference; the next :meth:`update` returns zeros again."""
        self._last = None

    def update(self, left_counts: int, right_counts: int) -> tuple[float, float, float]:
        """The motion since the previous call, in the robot's frame at that call.

        Parameters
        ----------
        left_counts, right_counts : int
            Cumulative encoder counts (any integers; only their value modulo 2¹⁶ matters).

        Returns
        -------
        (dx_m, dy_m, dtheta_rad) : tuple of float
            Forward and leftward displacement, m, and the heading change, rad (counter-
            clockwise positive, not wrapped). Zeros on the first call.

        Raises
        ------
        ParameterError
            If a count is not an integer.
        """
        for name, c in (("left_counts", left_counts), ("right_counts", right_counts)):
            if isinstance(c, bool) or not isinstance(c, numbers.Integral):
                raise ParameterError(f"{name} must be an integer encoder count, got {c!r}")
        now = (int(left_counts), int(right_counts))
        last, self._last = self._last, now
        if last is None:
            return 0.0, 0.0, 0.0
        k = metres_per_count()
        d_left = wrap_int16(now[0] - last[0]) * k
        d_right = wrap_int16(now[1] - last[1]) * k
        ds = 0.5 * (d_left + d_right)
        dtheta = (d_right - d_left) / WHEEL_BASE_M
        dx, dy, _ = diff_drive_step_scalar(0.0, 0.0, 0.0, ds, dtheta, 1.0)
        return dx, dy, dtheta
