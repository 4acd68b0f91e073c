"""The Create 2 stream parser under faults: rogue frames, drops and cost per frame.

A stream of frames of the driver's packets (7, 35, 22, 25, 26, 43, 44) with random values is
corrupted at a given rate (each faulty frame garbled, truncated or partly duplicated, as the
simulated Create 2 does) and parsed whole, with and without confirmation (the next frame's
header must follow). Reported per mode: frames emitted, rogue frames (values no frame sent
had), intact frames lost, and the parser's counters; then the parser's cost per frame on a
clean stream, best of ``--repeats``. Written to ``benchmarks/results/create2_stream.{md,json}``
(unless ``--quick``) with its provenance.

    .venv/bin/python benchmarks/create2_stream.py [--frames N] [--seed S] [--repeats R]
                                                  [--quick] [--out DIR]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _common
from feeler.robots import create2 as oi
from feeler.robots.create2_sim import FAULT_KINDS, corrupt
from feeler.robots.serial_driver import DEFAULT_PACKETS


def _stream(ids, n, rate, rng):
    wire, sent, intact = bytearray(), set(), 0
    for _ in range(n):
        values = {}
        for i in ids:
            spec = oi.PACKETS[i]
            bits = 8 * spec.size
            low = -(1 << (bits - 1)) if spec.signed else 0
            values[i] = int(rng.integers(low, low + (1 << bits)))
        frame = oi.encode_stream_frame(ids, values)
        sent.add(tuple(values.values()))
        piece = frame
        if rng.random() < rate:
            piece = corrupt(frame, FAULT_KINDS[int(rng.integers(3))], rng)
        intact += piece.count(frame)  # a duplicated span may hold the whole frame again
        wire += piece
    return bytes(wire), sent, intact


def render(report: dict) -> str:
    """The markdown of a report."""
    st = report["settings"]
    lines = [f"# Create 2 stream parser, packets {st['packets']}, {st['frames']} frames per run",
             "", f"Command: `{report['command']}`", "",
             "| fault rate | confirm | emitted | rogue | intact lost | bad checksums | resyncs "
             "| unconfirmed |", "|---|---|---|---|---|---|---|---|"]
    for r in report["faults"]:
        lines.append(f"| {r['fault_rate']:g} | {r['confirm']} | {r['emitted']} | {r['rogue']} "
                     f"| {r['intact_lost']} | {r['bad_checksums']} | {r['resyncs']} "
                     f"| {r['unconfirmed']} |")
    lines += ["", "| parser, clean stream in 64-byte chunks | µs per frame (best) |",
              "|---|---|"]
    lines += [f"| confirm={r['confirm']} | {r['us_per_frame']:.2f} |" for r in report["cost"]]
    lines += ["", "## Machine", "", *_common.machine_lines(report["machine"]), ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="20 000 frames, 2 repeats, no files")
    ap.add_argument("--out", type=Path, default=None, help="results folder")
    args = ap.parse_args(argv)
    t0, load_start = time.perf_counter(), _common.load_average()
    frames, repeats = (20_000, 2) if args.quick else (args.frames, args.repeats)
    ids = DEFAULT_PACKETS
    faults = []
    for rate in (0.05, 0.3):
        wire, sent, intact = _stream(ids, frames, rate, np.random.default_rng(args.seed))
        for confirm in (False, True):
            p = oi.StreamParser(ids, confirm=confirm)
            out = p.feed(wire)
            rogue = sum(tuple(f.values()) not in sent for f in out)
            faults.append({"fault_rate": rate, "confirm": confirm, "emitted": len(out),
                           "rogue": rogue, "intact_lost": intact - (len(out) - rogue),
                           "bad_checksums": p.bad_checksums, "resyncs": p.resyncs,
                           "unconfirmed": p.unconfirmed})
    clean, _, _ = _stream(ids, 20_000, 0.0, np.random.default_rng(args.seed))
    chunks = [clean[i:i + 64] for i in range(0, len(clean), 64)]  # 64-byte reads
    cost = [{"confirm": confirm,
             "us_per_frame": 1e6 * min(_time(ids, chunks, confirm) for _ in range(repeats))
             / 20_000} for confirm in (False, True)]
    report = {
        "command": _common.command(__file__, sys.argv[1:] if argv is None else argv),
        "date_utc": _common.utc_now(),
        "settings": {"packets": list(ids), "frames": frames, "repeats": repeats,
                     "seed": args.seed, "quick": args.quick},
        "machine": _common.machine_info(),
        "faults": faults,
        "cost": cost,
    }
    _common.publish(report, render, stem="create2_stream",
                    out=_common.results_dir(args.out, args.quick), load_start=load_start, t0=t0)
    return 0


def _time(ids, chunks, confirm):
    p = oi.StreamParser(ids, confirm=confirm)
    t = time.perf_counter()
    for c in chunks:
        p.feed(c)
    return time.perf_counter() - t


if __name__ == "__main__":
    raise SystemExit(main())
