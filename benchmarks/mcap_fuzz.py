"""Damaged MCAP files: does the reader refuse them, or hand back samples that were never written?

Two valid files are written by their libraries' own writers: a ``feeler live --record`` run
(feeler's recorder on the ``mcap`` writer: ``/samples`` blocks of two whisker channels at
2 kHz, results, odometry) and a ROS 2 bag's MCAP storage file (rosbags' writer, one
``sensor_msgs/msg/Imu`` topic). Each is damaged many times: every case is a single bit flip
at a random offset, or a byte-level mutation (a byte overwritten, a truncation, a slice
deleted, duplicated or inserted), plus every file of 1 to 5 bytes. Each damaged file is read
by

- **feeler**: :func:`feeler.signals.read_recording` (the file as ``--data`` reads it), and
- **naive**: the ``mcap`` library's ``make_reader(...).iter_messages()`` without CRC checks,
  the way feeler read its recordings before (for the ROS file, rosbags' reader alone),

and each outcome is counted: refused with a ``DataError`` (feeler) or any exception (naive);
read back with exactly the samples written; read back with *changed* samples (silent
corruption); or another exception type escaping feeler (a crash).

Usage::

    python benchmarks/mcap_fuzz.py           # writes benchmarks/results/mcap_fuzz.{md,json}
    python benchmarks/mcap_fuzz.py --quick   # 100 cases a file, prints only

Exit status 0 when the goal holds for feeler (no exception other than a DataError and no
changed samples over at least 1,500 damaged files), 1 otherwise.
"""

from __future__ import annotations

import argparse
import collections
import json
import logging
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from feeler.errors import DataError
from feeler.runtime.record import McapRecorder
from feeler.signals import read_recording

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common

logger = logging.getLogger("benchmarks.mcap_fuzz")

GOAL_FILES = 1500
LIVE = "feeler live recording"
IMU = "sensor_msgs/msg/Imu"


def live_recording(path: Path, seed: int) -> np.ndarray:
    """A small ``feeler live --record`` run: 2 s of 2 channels at 2 kHz in 0.1 s blocks."""
    rng = np.random.default_rng(seed)
    x = np.round(rng.normal(size=(2, 4000)), 6)
    rec = McapRecorder(path, metadata={"command": "feeler live (benchmark)"})
    t = 0
    for k in range(20):
        block = x[:, 200 * k: 200 * (k + 1)]
        rec.write("/samples", {"start_sample": 200 * k, "rate_hz": 2000.0,
                               "channels": ["wx", "wy"], "samples": block.tolist()}, t)
        rec.write("/result", {"classes": ["a", "b"], "loglik": [-1.0, -2.0], "label": "a"}, t)
        rec.write("/odometry", {"dx_m": 0.01, "dy_m": 0.0, "dtheta_rad": 0.0}, t)
        t += 100_000_000
    rec.close()
    return x


def ros_mcap(folder: Path, seed: int) -> tuple[Path, np.ndarray]:
    """A ROS 2 bag in MCAP storage (rosbags' writer): 400 IMU messages at 200 Hz."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    rng = np.random.default_rng(seed)
    values = np.round(rng.normal(size=(400, 6)), 6)
    t0 = 1_700_000_000_000_000_000
    with Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/imu", IMU, typestore=store)
        for i, v in enumerate(values):
            t = t0 + i * 5_000_000
            hdr = T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9),
                frame_id="imu")
            v3 = T["geometry_msgs/msg/Vector3"]
            msg = T[IMU](header=hdr,
                         orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                         orientation_covariance=np.zeros(9),
                         angular_velocity=v3(*map(float, v[:3])),
                         angular_velocity_covariance=np.zeros(9),
                         linear_acceleration=v3(*map(float, v[3:])),
                         linear_acceleration_covariance=np.zeros(9))
            w.write(conn, t + 1_000_000, store.serialize_cdr(msg, IMU))
    (storage,) = folder.glob("*.mcap")
    return storage, values.T


def mutate(base: bytes, rng: np.random.Generator, kind: str) -> bytes:
    """One damaged copy of ``base``: a single bit flip, or one byte-level mutation."""
    b = bytearray(base)
    n = len(b)
    i = int(rng.integers(0, n))
    if kind == "flip":
        b[i] ^= 1 << int(rng.integers(0, 8))
        return bytes(b)
    op = str(rng.choice(["byte", "truncate", "delete", "duplicate", "insert"]))
    k = int(rng.integers(1, 65))
    if op == "byte":
        b[i] = int(rng.choice([0x00, 0xFF, 0x7F, 0x80, int(rng.integers(0, 256))]))
        if b == bytearray(base):
            b[i] ^= 0x01
    elif op == "truncate":
        del b[i:]
    elif op == "delete":
        del b[i: i + k]
    elif op == "duplicate":
        b[i:i] = base[i: i + k]
    else:
        b[i:i] = rng.bytes(int(rng.integers(1, 9)))
    return bytes(b)


def carries_crcs(path: Path) -> bool:
    """Whether the file's chunks or data section carry a CRC (0 means none was written)."""
    from mcap.records import Chunk, DataEnd
    from mcap.stream_reader import StreamReader

    with open(path, "rb") as fh:
        return any((isinstance(r, Chunk) and r.uncompressed_crc != 0)
                   or (isinstance(r, DataEnd) and r.data_section_crc != 0)
                   for r in StreamReader(fh, emit_chunks=True).records)


def naive_read(path: Path, ros: bool) -> np.ndarray:
    """The samples as a reader without CRC checks sees them (any exception propagates)."""
    if ros:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore

        rows = []
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as r:
            for conn, _, raw in r.messages():
                m = r.deserialize(raw, conn.msgtype)
                w, a = m.angular_velocity, m.linear_acceleration
                rows.append([w.x, w.y, w.z, a.x, a.y, a.z])
        return np.asarray(rows, dtype=float).T
    from mcap.reader import make_reader

    blocks = []
    with open(path, "rb") as fh:
        for _, _, msg in make_reader(fh).iter_messages(topics=["/samples"]):
            d = json.loads(msg.data)
            blocks.append((int(d["start_sample"]), np.asarray(d["samples"], dtype=float)))
    blocks.sort(key=lambda b: b[0])
    return np.concatenate([b for _, b in blocks], axis=1)


def outcome(read, truth: np.ndarray, feeler: bool) -> tuple[str, str | None]:
    """``refused``, ``same``, ``changed`` or ``crash`` (feeler: not a DataError)."""
    try:
        x = read()
    except DataError:
        return "refused", None
    except Exception as exc:  # what escapes feeler is what is being counted
        return ("crash", type(exc).__name__) if feeler else ("refused", None)
    same = x.shape == truth.shape and np.array_equal(x, truth)
    return ("same" if same else "changed"), None


def run(n_flips: int, n_bytes: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    out: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        live = root / "live.mcap"
        live_x = live_recording(live, seed)
        ros, ros_x = ros_mcap(root / "bag", seed)
        bases = {LIVE: (live, live_x, False),
                 "ROS 2 bag, MCAP storage (rosbags)": (ros, ros_x, True)}
        for name, (path, truth, is_ros) in bases.items():
            base = path.read_bytes()
            assert np.array_equal(read_recording(path).samples, truth), name
            cases = ([("single bit flip", mutate(base, rng, "flip")) for _ in range(n_flips)]
                     + [("byte-level mutation", mutate(base, rng, "bytes"))
                        for _ in range(n_bytes)]
                     + [("1-5 byte file", base[:k]) for k in range(1, 6)])
            counts: dict = {}
            crashes: collections.Counter = collections.Counter()
            target = root / f"damaged{path.suffix}"
            for kind, data in cases:
                target.write_bytes(data)
                row = counts.setdefault(kind, {"files": 0, "feeler": collections.Counter(),
                                               "naive": collections.Counter()})
                row["files"] += 1
                got, exc = outcome(lambda: read_recording(target).samples, truth, True)  # noqa: B023
                row["feeler"][got] += 1
                if exc:
                    crashes[exc] += 1
                row["naive"][outcome(lambda: naive_read(target, is_ros), truth, False)[0]] += 1  # noqa: B023
            out[name] = {
                "file_bytes": len(base),
                "carries_crcs": carries_crcs(path),
                "cases": {k: {"files": v["files"], "feeler": dict(v["feeler"]),
                              "naive": dict(v["naive"])} for k, v in counts.items()},
                "feeler_crash_types": dict(crashes),
            }
    return out


def totals(results: dict) -> dict:
    """Per file: damaged files, exceptions other than DataError, changed samples (feeler and
    naive); the goal is judged on each file that carries CRCs (feeler's own recordings)."""
    out = {}
    for name, r in results.items():
        cs = r["cases"].values()
        out[name] = {
            "damaged_files": sum(c["files"] for c in cs),
            "feeler_non_data_errors": sum(c["feeler"].get("crash", 0) for c in cs),
            "feeler_changed_samples": sum(c["feeler"].get("changed", 0) for c in cs),
            "naive_changed_samples": sum(c["naive"].get("changed", 0) for c in cs),
            "carries_crcs": r["carries_crcs"],
        }
    live = out[LIVE]
    out["goal_met"] = (live["damaged_files"] >= GOAL_FILES and live["feeler_non_data_errors"] == 0
                       and live["feeler_changed_samples"] == 0
                       and all(v["feeler_non_data_errors"] == 0 for k, v in out.items()
                               if k != "goal_met" and isinstance(v, dict)))
    return out


def render_markdown(report: dict) -> str:
    t = report["totals"]
    lines = [
        "# Damaged MCAP files: refused, or read back as written",
        "",
        f"Command: `{report['command']}`  ",
        f"Date (UTC): {report['date_utc']}; whole run {report['settings']['wall_time_s']} s",
        "",
        "Each damaged file is read by feeler (`read_recording`) and by a naive reader (the "
        "`mcap` library's `make_reader().iter_messages()` without CRC checks, as feeler read "
        "its recordings before; rosbags alone for the ROS file). refused: feeler raised a "
        "`DataError` (naive: any exception); same: exactly the samples written; **changed**: "
        "other samples, silently; crash: an exception other than `DataError` escaped feeler.",
        "",
        "| file | damage | files | feeler refused | feeler same | **feeler changed** | "
        "feeler crash | naive refused | naive same | **naive changed** |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in report["results"].items():
        for kind, c in r["cases"].items():
            f, n = c["feeler"], c["naive"]
            lines.append(
                f"| {name} ({r['file_bytes']:,} B) | {kind} | {c['files']} | "
                f"{f.get('refused', 0)} | {f.get('same', 0)} | {f.get('changed', 0)} | "
                f"{f.get('crash', 0)} | {n.get('refused', 0)} | {n.get('same', 0)} | "
                f"{n.get('changed', 0)} |")
    lines += ["", f"## Goal: 0 non-DataError exceptions and 0 changed samples over ≥ "
              f"{GOAL_FILES:,} damaged MCAP files", ""]
    for name in report["results"]:
        v = t[name]
        crc = "carries CRCs" if v["carries_crcs"] else "carries no CRC (every CRC field 0)"
        lines.append(
            f"- {name} ({crc}): {v['damaged_files']:,} damaged files, "
            f"{v['feeler_non_data_errors']} exceptions other than DataError, "
            f"{v['feeler_changed_samples']} read back with changed samples (naive reader: "
            f"{v['naive_changed_samples']} changed).")
    lines += [
        "",
        f"Goal on feeler's own recordings: {'met' if t['goal_met'] else 'NOT met'}. A file "
        "written without CRCs (rosbags' MCAP writer writes none) cannot tell a flipped bit in a "
        "message from a true value: there feeler refuses what does not parse but cannot catch "
        "every changed sample.",
        "",
        "## Machine",
        "",
        *_common.machine_lines(report["machine"]),
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="benchmarks/mcap_fuzz.py",
        description="damaged MCAP files through feeler's reader and a naive one")
    parser.add_argument("--quick", action="store_true",
                        help="100 cases a file; writes files only if --out is given")
    parser.add_argument("--out", type=Path, default=None,
                        help="directory for mcap_fuzz.md/.json (default benchmarks/results)")
    parser.add_argument("--flips", type=int, default=None,
                        help="single bit flips per file (default 1505)")
    parser.add_argument("--bytes", type=int, default=None,
                        help="byte-level mutations per file (default 300)")
    parser.add_argument("--seed", type=int, default=0)
    args_list = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(args_list)
    logging.basicConfig(level=logging.WARNING, format="%(message)s", stream=sys.stderr)
    n_flips = args.flips or (70 if args.quick else 1505)
    n_bytes = args.bytes or (30 if args.quick else 300)
    out = _common.results_dir(args.out, args.quick)
    load_start = _common.load_average()
    t0 = time.perf_counter()
    results = run(n_flips, n_bytes, args.seed)
    from importlib.metadata import version

    report = {
        "command": _common.command(__file__, args_list),
        "date_utc": _common.utc_now(),
        "settings": {"flips_per_file": n_flips, "byte_mutations_per_file": n_bytes,
                     "seed": args.seed, "wall_time_s": None},
        "machine": _common.machine_info({"mcap": version("mcap"),
                                         "rosbags": version("rosbags")}),
        "results": results,
        "totals": totals(results),
    }
    _common.publish(report, render_markdown, stem="mcap_fuzz", out=out, load_start=load_start,
                    t0=t0)
    return 0 if report["totals"]["goal_met"] or args.quick else 1


if __name__ == "__main__":
    sys.exit(main())
