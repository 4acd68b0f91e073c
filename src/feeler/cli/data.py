"""``feeler dataset synth|info|convert`` and ``feeler features``."""

from __future__ import annotations

import argparse
import csv
import logging
from pathlib import Path

from feeler._files import atomic_write, staged_dir
from feeler._validation import check_choice, check_int, check_real
from feeler.cli.common import (
    add_command,
    add_data_options,
    add_format_options,
    check_window_options,
    dump_json,
    load,
)
from feeler.cli.names import names_of
from feeler.errors import ParameterError

# numpy, the readers and the feature sets are imported by the commands that use them, so
# that building the parsers (every ``--help``) imports none of them.

logger = logging.getLogger(__name__)

DATASET_PRESETS = ("giguere2009", "crunchbot2011")


def register(sub: argparse._SubParsersAction) -> None:
    ds = add_command(
        sub, "dataset", "make, inspect or convert datasets",
        examples=["dataset synth --preset giguere2009 --out rod", "dataset info rod",
                  "dataset convert rod --out rod-npz --to npz"],
    )
    dsub = ds.add_subparsers(dest="dataset_command", required=True, metavar="{synth,info,convert}")

    p = add_command(
        dsub, "synth", "write a built-in synthetic dataset folder",
        details="giguere2009: <out>/<surface>/runNN.wav (rod, 4 kHz, 8 bit) and manifest.json. "
        "crunchbot2011: <out>/textures/<texture>/runNN.npz (whisker, 2 kHz, 16 bit, wx and wy), "
        "<out>/contacts.npz (X, r_mm, whisker_id, rate_hz) and manifest.json; --data <out> "
        "reads the texture dataset <out>/textures. The folder appears only when complete.",
        examples=["dataset synth --preset giguere2009 --out rod --seconds-per-class 60",
                  "dataset synth --preset crunchbot2011 --out whiskers && "
                  "feeler evaluate --data whiskers --model naive-bayes --window-s 0.1"],
    )
    p.add_argument("--preset", required=True, choices=DATASET_PRESETS, help="which dataset")
    p.add_argument("--out", required=True, help="folder to write (created)")
    p.add_argument("--seconds-per-class", type=float, default=120.0,
                   help="recorded seconds per class")
    p.add_argument("--runs-per-class", type=int, default=4, help="runs (files) per class")
    p.add_argument("--difficulty", type=float, default=1.0,
                   help="giguere2009 only: scales the surfaces' patchiness and run-to-run spread")
    p.add_argument("--whiskers", type=int, default=4,
                   help="crunchbot2011 only: object whiskers of the contact set")
    p.add_argument("--whisker-law", default="cantilever", metavar="LAW",
                   help="crunchbot2011 only: how contacts bend the whisker, cantilever "
                   "(small deflection, the default) or elastica (large deflection, sliding "
                   "contact)")
    p.add_argument("--speeds", default=None, metavar="V1,V2,...",
                   help="giguere2009 only: drag every surface at each of these speeds (m/s), "
                   "each surface and speed a class of its own, <surface>@<speed>mps (two "
                   "speeds: a 20-class set); default one speed, 0.7 m/s")
    p.add_argument("--rod-model", default="physical", metavar="MODEL",
                   help="giguere2009 only: physical (surfaces from physical parameters, the "
                   "default) or calibrated (pulled towards the paper's 1 s confusions)")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.set_defaults(func=cmd_synth, output_dirs=("out",))

    p = add_command(
        dsub, "info", "summarise a dataset or one recording: classes, runs, seconds, rate, "
        "channels",
        details="A ROS bag also gets each topic's clock: rate from the median interval, "
        "jitter (standard deviation of the intervals), largest gap, and whether it is even "
        "enough to read without --resample-hz.",
        outputs="  --json: root, rate_hz, channels, n_runs, total_s (seconds), classes "
        "({class: {runs, seconds}}); a ROS bag adds topics ({topic: {msgtype, n_messages, "
        "rate_hz, interval_s, jitter_s, largest_gap_s, even, ...}}) and uneven (null, or why "
        "it needs --resample-hz)",
        examples=["dataset info rod", "dataset info rod/grass/run00.wav --json info.json",
                  "dataset info run.mcap  # a feeler live --record run: its /samples",
                  "dataset info drive.bag --topic /imu/data --json info.json"],
    )
    p.add_argument("path", help="dataset folder or recording (.wav, .csv, .npz, .mcap, "
                   ".bag, .db3, a ROS 2 bag folder)")
    add_format_options(p)
    p.add_argument("--json", default=None, metavar="OUT",
                   help="also write the summary as JSON ('-': stdout)")
    p.set_defaults(func=cmd_info, output_files=("json",))

    p = add_command(
        dsub, "convert", "rewrite a dataset as a folder of NPZ or WAV files",
        details="Writes <out>/<label>/<run>.npz|wav (a recording with several labels goes to "
        "<out>/mixed/, its labels in a .labels.csv sidecar for WAV). The files appear only "
        "when all are written.",
        examples=["dataset convert tests/data/borealtc-mini --out mini --channels az,wz",
                  "dataset convert run.mcap --out run-npz",
                  "dataset convert drive_bag --topic /imu/data --resample-hz 200 --out drive"],
    )
    p.add_argument("path", help="dataset folder or recording (.wav, .csv, .npz, .mcap, "
                   ".bag, .db3, a ROS 2 bag folder)")
    p.add_argument("--out", required=True, help="folder to write (created)")
    p.add_argument("--to", default="npz", choices=["npz", "wav"],
                   help="npz keeps every field; wav needs samples within full scale 1")
    add_format_options(p)
    p.set_defaults(func=cmd_convert, output_dirs=("out",))

    p = add_command(
        sub, "features", "export one row of features per window as CSV",
        outputs="  CSV columns: run_id, label, start_s, then <channel>__<feature>",
        examples=["features --data rod --window-s 1 --out features.csv"],
    )
    add_data_options(p)
    p.add_argument("--features", default="paper8",
                   help=f"feature set ({', '.join(names_of('feeler.features:FEATURE_SETS'))})")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.set_defaults(func=cmd_features, output_files=("out",))


def cmd_synth(args: argparse.Namespace) -> int:
    from feeler.synth import ROD_MODELS, WHISKER_LAWS, write_rod_dataset

    check_real("seconds_per_class", args.seconds_per_class, low=0, low_open=True)
    check_int("runs_per_class", args.runs_per_class, low=1)
    if args.preset == "crunchbot2011":
        from feeler.synth import write_crunchbot2011_dataset

        check_int("whiskers", args.whiskers, low=1)
        check_choice("whisker_law", args.whisker_law, WHISKER_LAWS)
        with staged_dir(args.out) as tmp:
            write_crunchbot2011_dataset(
                tmp,
                seconds_per_class=args.seconds_per_class,
                runs_per_class=args.runs_per_class,
                seed=args.seed,
                n_whiskers=args.whiskers,
                whisker_law=args.whisker_law,
            )
        out = Path(args.out)
        print(
            f"wrote {args.preset} dataset to {out}: texture recordings in {out / 'textures'} "
            f"(--data {out} reads them), contacts in {out / 'contacts.npz'}"
        )
        return 0
    check_choice("rod_model", args.rod_model, ROD_MODELS)
    with staged_dir(args.out) as tmp:
        write_rod_dataset(
            tmp,
            seconds_per_class=args.seconds_per_class,
            runs_per_class=args.runs_per_class,
            seed=args.seed,
            difficulty=args.difficulty,
            rod_model=args.rod_model,
            speeds_mps=_speeds(args.speeds),
        )
    print(f"wrote {args.preset} dataset to {args.out}")
    return 0


def _speeds(text: str | None) -> list[float] | None:
    """``--speeds 0.3,0.7`` as floats; a clear error for anything else."""
    if text is None:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError(
            f"--speeds must be comma-separated speeds in m/s such as 0.3,0.7, got {text!r}"
        ) from None


def _info_args(args: argparse.Namespace) -> argparse.Namespace:
    return argparse.Namespace(
        data=args.path, format=args.format, channels=args.channels, rate_hz=args.rate_hz,
        topics=args.topics, resample_hz=args.resample_hz, labels_topic=args.labels_topic,
    )


def _bag_summary(args: argparse.Namespace) -> dict:
    """The summary of one ROS bag, with its topics' clocks; uneven stamps are reported, not
    refused (the rate is then the first topic's median, the time what all topics cover)."""
    from feeler.signals import UnevenStampsError, inspect_rosbag

    stamps = inspect_rosbag(args.path, topics=args.topics)
    try:
        s = load(_info_args(args)).summary()
        s["uneven"] = None
    except UnevenStampsError as exc:
        first = next(iter(stamps.values()))
        names = [c for st in stamps.values() for c in st.channels]
        if args.channels is not None:
            names = list(args.channels)
        span = min(st.end_s for st in stamps.values()) - max(st.start_s for st in stamps.values())
        s = {"root": args.path, "rate_hz": first.rate_hz, "channels": names, "n_runs": 1,
             "total_s": round(max(span, 0.0) + first.interval_s, 3), "classes": {},
             "uneven": str(exc)}
    s["topics"] = {t: st.as_dict() for t, st in stamps.items()}
    return s


def cmd_info(args: argparse.Namespace) -> int:
    from feeler.signals import is_rosbag

    s = _bag_summary(args) if is_rosbag(args.path) else load(_info_args(args)).summary()
    print(
        f"{s['root']}: {s['n_runs']} run{'s' if s['n_runs'] != 1 else ''}, {s['total_s']:.1f} s, "
        f"{s['rate_hz']:g} Hz, channels {', '.join(s['channels'])}"
    )
    if s["classes"]:
        width = max(5, *(len(c) for c in s["classes"]))
        print(f"  {'class':<{width}}  runs  seconds")
        for c, v in s["classes"].items():
            print(f"  {c:<{width}}  {v['runs']:>4}  {v['seconds']:>7.1f}")
    else:
        print("  unlabelled (no class folder, label field or .labels.csv sidecar)")
    for t, st in s.get("topics", {}).items():
        print(
            f"  {t} ({st['msgtype']}): {st['n_messages']} messages, {st['rate_hz']:.6g} Hz "
            f"(median interval {1e3 * st['interval_s']:.4g} ms), jitter "
            f"{1e3 * st['jitter_s']:.3g} ms, largest gap {1e3 * st['largest_gap_s']:.4g} ms"
            f"{'' if st['even'] else ', uneven'}"
        )
    if s.get("uneven"):
        print("  uneven stamps: reading it needs --resample-hz HZ")
    dump_json(s, args.json)
    return 0


def cmd_convert(args: argparse.Namespace) -> int:
    import numpy as np

    from feeler.signals import write_npz, write_wav

    ds = load(_info_args(args))
    if args.to == "wav":  # refuse before writing anything
        for rec in ds:
            scale = float(np.max(np.abs(rec.samples)))
            if scale > 1.0:
                raise ParameterError(
                    f"{rec.source}: samples reach {scale:g}, beyond WAV full scale 1; use --to npz"
                )
    with staged_dir(args.out) as out:
        for rec in ds:
            label = rec.label or "mixed"
            name = rec.run_id.replace("/", "_").removeprefix(f"{label}_") + f".{args.to}"
            target = out / label / name
            target.parent.mkdir(parents=True, exist_ok=True)
            if args.to == "npz":
                write_npz(target, rec)
            else:
                write_wav(target, rec, dtype="float32")
    print(f"wrote {len(ds)} recordings to {args.out}")
    return 0


def cmd_features(args: argparse.Namespace) -> int:
    from feeler.features import FeatureExtractor
    from feeler.signals import make_windows

    check_window_options(args)
    ds = load(args)
    w = make_windows(ds, window_s=args.window_s, hop_s=args.hop_s, straddle=args.straddle)
    fx = FeatureExtractor(args.features, channels=list(w.channels)).fit(w.X)
    F = fx.transform(w.X)
    names = fx.get_feature_names_out().tolist()
    with atomic_write(args.out, newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["run_id", "label", "start_s", *names])
        for g, lab, t, row in zip(w.groups, w.y, w.start_s, F, strict=True):
            wr.writerow([g, lab, f"{t:.6f}", *(repr(float(v)) for v in row)])
    print(f"wrote {len(w)} windows × {len(names)} features to {args.out}")
    return 0
