"""Shared fixtures: the BorealTC excerpt, a seeded generator and the reader-fuzzing helpers."""

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import strategies as st

from feeler.errors import DataError, DataWarning

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def borealtc_root() -> Path:
    """Two runs of each of five BorealTC terrains, 30 s each (CC0; see its README.md)."""
    return DATA / "borealtc-mini"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240601)


# ---------------------------------------------------------------- reader fuzzing

_WIDTH_MAX = {1: 0xFF, 2: 0xFFFF, 4: 0xFFFFFFFF}


class Mutator:
    """Mutations of a valid file's bytes or text, drawn from a hypothesis ``data`` object.

    Byte operations: bit flips, byte overwrites, truncations, duplicated, deleted and inserted
    slices, and header fields (given as ``name -> (offset, width)``, little-endian) set to 0,
    their largest value or a small number. Text operations work on CSV cells and lines.
    """

    BYTE_OPS = ("flip", "byte", "truncate", "duplicate", "delete", "insert", "field")
    CELLS = ("", "nan", "inf", "-inf", "NaN", "1e999", "-1e999", "abc", "0x10", "1,5", " ", "#",
             '"', "1e-320", "0", "-1", "1e308")
    TEXT_OPS = ("cell", "split", "join", "rename", "drop_line", "dup_line", "swap_lines",
                "blank_line", "crlf", "bom")

    def __init__(self, data):
        self.data = data

    def _int(self, lo: int, hi: int) -> int:
        return self.data.draw(st.integers(lo, hi))

    def _pick(self, options):
        return self.data.draw(st.sampled_from(options))

    def bytes(self, base: bytes, fields=None, max_ops: int = 3) -> bytes:
        b = bytearray(base)
        ops = [op for op in self.BYTE_OPS if op != "field" or fields]
        for _ in range(self._int(1, max_ops)):
            op = self._pick(ops)
            n = len(b)
            i = self._int(0, max(n - 1, 0))
            k = self._int(1, 64)
            if op == "flip" and n:
                b[i] ^= 1 << self._int(0, 7)
            elif op == "byte" and n:
                b[i] = self._pick((0x00, 0xFF, 0x7F, 0x80, self._int(0, 255)))
            elif op == "truncate":
                del b[self._int(0, n) :]
            elif op == "duplicate":
                b[i:i] = b[i : i + k]
            elif op == "delete":
                del b[i : i + k]
            elif op == "insert":
                b[i:i] = bytes(self._int(0, 255) for _ in range(self._int(1, 8)))
            elif op == "field":
                off, width = fields[self._pick(sorted(fields))]
                top = _WIDTH_MAX[width]
                value = self._pick((0, top, 1, 2, 3, 33, self._int(0, top)))
                if off + width <= len(b):
                    b[off : off + width] = value.to_bytes(width, "little")
        return bytes(b)

    def text(self, base: str, max_ops: int = 3) -> str:
        lines = base.split("\n")
        for _ in range(self._int(1, max_ops)):
            op = self._pick(self.TEXT_OPS)
            r = 0 if op == "rename" and self._int(0, 1) else self._int(0, len(lines) - 1)
            cells = lines[r].split(",")
            c = self._int(0, len(cells) - 1)
            if op == "cell":
                cells[c] = self._pick(self.CELLS)
            elif op == "split":
                cells[c] = cells[c][: len(cells[c]) // 2] + "," + cells[c][len(cells[c]) // 2 :]
            elif op == "join" and len(cells) > 1:
                cells[c : c + 2] = ["".join(cells[c : c + 2])]
            elif op == "rename":
                cells[c] = self._pick(("", "time", "ax", "Time", "x y", cells[0], "ä"))
            elif op == "drop_line":
                del lines[r]
                cells = None
            elif op == "dup_line":
                lines.insert(r, lines[r])
                cells = None
            elif op == "swap_lines":
                s = self._int(0, len(lines) - 1)
                lines[r], lines[s] = lines[s], lines[r]
                cells = None
            elif op == "blank_line":
                lines.insert(r, "")
                cells = None
            elif op == "crlf":
                lines[r] += "\r"
                cells = None
            elif op == "bom":
                lines[0] = "\ufeff" + lines[0]
                cells = None
            if cells is not None and r < len(lines):
                lines[r] = ",".join(cells)
            if not lines:
                lines = [""]
        return "\n".join(lines)


@pytest.fixture(scope="session")
def mutator():
    """The :class:`Mutator` class (stateless, so safe to share across hypothesis examples)."""
    return Mutator


@pytest.fixture(scope="session")
def read_or_refuse():
    """Call a reader under strict warnings: return what it loads, or None if it refuses.

    It must refuse with a :class:`~feeler.errors.DataError` whose message names one of
    ``names``; any other exception, and any warning other than feeler's own
    :class:`~feeler.errors.DataWarning`, fails the test.
    """
    def call(reader, *names):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", DataWarning)
            try:
                return reader()
            except DataError as exc:
                assert any(str(n) in str(exc) for n in names), f"{exc} names none of {names}"
                return None

    return call


# ---------------------------------------------------------------- ROS bags


def _bag_message(types: dict, msgtype: str, stamp_ns: int, value):
    """One message of ``msgtype`` built from the typestore's classes ``types``."""
    if msgtype == "std_msgs/msg/Float32MultiArray":
        layout = types["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return types[msgtype](layout=layout, data=np.asarray(value, dtype=np.float32))
    if msgtype == "std_msgs/msg/String":
        return types[msgtype](data=str(value))
    hdr_cls = types["std_msgs/msg/Header"]
    stamp = types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    extra = {"seq": 0} if "seq" in hdr_cls.__dataclass_fields__ else {}  # ROS 1 headers
    header = hdr_cls(stamp=stamp, frame_id="base_link", **extra)
    v3 = types["geometry_msgs/msg/Vector3"]
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        return types[msgtype](header=header, vector=v3(*map(float, value)))
    assert msgtype == "sensor_msgs/msg/Imu", msgtype
    w, a = value[:3], value[3:]
    return types[msgtype](
        header=header,
        orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=np.zeros(9),
        angular_velocity=v3(*map(float, w)),
        angular_velocity_covariance=np.zeros(9),
        linear_acceleration=v3(*map(float, a)),
        linear_acceleration_covariance=np.zeros(9),
    )


def write_bag(path, topics: dict, *, storage: str = "sqlite3", receive_ns: dict | None = None):
    """Write a ROS bag with rosbags' own writers.

    ``topics`` maps a topic to ``(msgtype, stamps_ns, values)``, one value row per message;
    ``storage`` is ``ros1`` (a ``.bag`` file), ``sqlite3`` or ``mcap`` (a ROS 2 bag folder).
    A message is received at ``receive_ns[topic][i]`` when given, else 1.5 ms after its
    stamp. Returns ``path``.
    """
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    ros1 = storage == "ros1"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    serialize = store.serialize_ros1 if ros1 else store.serialize_cdr
    if ros1:
        writer = Writer1(path)
    else:
        plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
        writer = Writer2(path, version=9, storage_plugin=plugin)
    entries = []
    for topic, (msgtype, stamps, values) in topics.items():
        got = (receive_ns or {}).get(topic)
        for i, (t, v) in enumerate(zip(stamps, values, strict=True)):
            entries.append((int(got[i]) if got is not None else int(t) + 1_500_000, topic, i,
                            msgtype, int(t), v))
    entries.sort(key=lambda e: (e[0], e[1], e[2]))
    with writer:
        conns = {t: writer.add_connection(t, m, typestore=store) for t, (m, _, _) in topics.items()}
        for recv, topic, _, msgtype, t, v in entries:
            writer.write(conns[topic], recv, serialize(_bag_message(store.types, msgtype, t, v),
                                                       msgtype))
    return path


@pytest.fixture(scope="session")
def bag_writer():
    """:func:`write_bag`, for test modules (``--import-mode=importlib`` keeps conftest out of
    reach of ``import``)."""
    return write_bag


# ---------------------------------------------------------------- processes


def _process_alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie waiting for its reaper counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.fixture(scope="session")
def alive():
    """``alive(pid)``: whether a process runs (for tests that kill real processes)."""
    return _process_alive
