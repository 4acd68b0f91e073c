"""``feeler dataset synth|info|convert`` and ``feeler features``."""

from __future__ import annotations

import argparse
import csv
import logging
from pathlib import Path

import numpy as np

from feeler.cli.common import add_data_options, dump_json, load
from feeler.errors import ParameterError
from feeler.features import FEATURE_SETS, FeatureExtractor
from feeler.signals import make_windows, write_npz, write_wav

logger = logging.getLogger(__name__)

DATASET_PRESETS = ("giguere2009", "crunchbot2011")


def register(sub: argparse._SubParsersAction) -> None:
    ds = sub.add_parser("dataset", help="make, inspect or convert datasets")
    dsub = ds.add_subparsers(dest="dataset_command", required=True, metavar="{synth,info,convert}")

    p = dsub.add_parser(
        "synth",
        help="write a built-in synthetic dataset folder",
        description="giguere2009: <out>/<surface>/runNN.wav (rod, 4 kHz, 8 bit). crunchbot2011: "
        "<out>/textures/<texture>/runNN.npz (whisker, 2 kHz, 16 bit, wx and wy; the dataset "
        "folder is <out>/textures) and <out>/contacts.npz (X, r_mm, whisker_id, rate_hz).",
    )
    p.add_argument("--preset", required=True, choices=DATASET_PRESETS)
    p.add_argument("--out", required=True, help="folder to write")
    p.add_argument("--seconds-per-class", type=float, default=120.0)
    p.add_argument("--runs-per-class", type=int, default=4)
    p.add_argument("--difficulty", type=float, default=1.0, help="giguere2009 only")
    p.add_argument("--whiskers", type=int, default=4, help="crunchbot2011: object whiskers")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_synth)

    p = dsub.add_parser("info", help="summarise a dataset: classes, runs, seconds, rate, channels")
    p.add_argument("path")
    p.add_argument("--format", default="auto", choices=["auto", "folder", "borealtc"])
    p.add_argument("--channels", type=lambda s: s.split(","), default=None)
    p.add_argument("--rate-hz", type=float, default=None)
    p.add_argument("--json", default=None, metavar="OUT", help="also write the summary as JSON")
    p.set_defaults(func=cmd_info)

    p = dsub.add_parser("convert", help="rewrite a dataset as a folder of NPZ or WAV files")
    p.add_argument("path")
    p.add_argument("--out", required=True)
    p.add_argument("--to", default="npz", choices=["npz", "wav"])
    p.add_argument("--format", default="auto", choices=["auto", "folder", "borealtc"])
    p.add_argument("--channels", type=lambda s: s.split(","), default=None)
    p.add_argument("--rate-hz", type=float, default=None)
    p.set_defaults(func=cmd_convert)

    p = sub.add_parser("features", help="export one row of features per window as CSV")
    add_data_options(p)
    p.add_argument(
        "--features", default="paper8", help=f"feature set ({', '.join(FEATURE_SETS.names())})"
    )
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(func=cmd_features)


def cmd_synth(args: argparse.Namespace) -> int:
    from feeler.synth import write_rod_dataset

    if args.preset == "crunchbot2011":
        from feeler.reproduce.crunchbot2011 import write_crunchbot2011_dataset

        out = write_crunchbot2011_dataset(
            args.out,
            seconds_per_class=args.seconds_per_class,
            runs_per_class=args.runs_per_class,
            seed=args.seed,
            n_whiskers=args.whiskers,
        )
        print(
            f"wrote {args.preset} dataset to {out}: texture recordings in {out}/textures, "
            f"contacts in {out}/contacts.npz"
        )
        return 0
    out = write_rod_dataset(
        args.out,
        seconds_per_class=args.seconds_per_class,
        runs_per_class=args.runs_per_class,
        seed=args.seed,
        difficulty=args.difficulty,
    )
    print(f"wrote {args.preset} dataset to {out}")
    return 0


def _info_args(args: argparse.Namespace) -> argparse.Namespace:
    return argparse.Namespace(
        data=args.path, format=args.format, channels=args.channels, rate_hz=args.rate_hz
    )


def cmd_info(args: argparse.Namespace) -> int:
    ds = load(_info_args(args))
    s = ds.summary()
    print(
        f"{s['root']}: {s['n_runs']} runs, {s['total_s']:.1f} s, {s['rate_hz']:g} Hz, "
        f"channels {', '.join(s['channels'])}"
    )
    width = max(len(c) for c in s["classes"])
    print(f"  {'class':<{width}}  runs  seconds")
    for c, v in s["classes"].items():
        print(f"  {c:<{width}}  {v['runs']:>4}  {v['seconds']:>7.1f}")
    dump_json(s, args.json)
    return 0


def cmd_convert(args: argparse.Namespace) -> int:
    ds = load(_info_args(args))
    out = Path(args.out)
    for rec in ds:
        label = rec.label or "mixed"
        target = (
            out / label / (rec.run_id.replace("/", "_").removeprefix(f"{label}_") + f".{args.to}")
        )
        target.parent.mkdir(parents=True, exist_ok=True)
        if args.to == "npz":
            write_npz(target, rec)
        else:
            scale = float(np.max(np.abs(rec.samples))) or 1.0
            if scale > 1.0:
                raise ParameterError(
                    f"{rec.source}: samples reach {scale:g}, beyond WAV full scale 1; use --to npz"
                )
            write_wav(target, rec, dtype="float32")
    print(f"wrote {len(ds)} recordings to {out}")
    return 0


def cmd_features(args: argparse.Namespace) -> int:
    ds = load(args)
    w = make_windows(ds, window_s=args.window_s, hop_s=args.hop_s, straddle=args.straddle)
    fx = FeatureExtractor(args.features, channels=list(w.channels)).fit(w.X)
    F = fx.transform(w.X)
    names = fx.get_feature_names_out().tolist()
    with open(args.out, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["run_id", "label", "start_s", *names])
        for g, lab, t, row in zip(w.groups, w.y, w.start_s, F, strict=True):
            wr.writerow([g, lab, f"{t:.6f}", *(repr(float(v)) for v in row)])
    print(f"wrote {len(w)} windows × {len(names)} features to {args.out}")
    return 0
