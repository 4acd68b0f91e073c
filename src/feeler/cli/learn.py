"""``feeler evaluate``, ``feeler train`` and ``feeler classify``."""

from __future__ import annotations

import argparse
import csv
import sys

import numpy as np
from threadpoolctl import threadpool_limits

from feeler import __version__
from feeler.cli.common import (
    add_compute_options,
    add_data_options,
    backend,
    dump_json,
    load,
    progress,
)
from feeler.errors import DataError
from feeler.evaluation import PROTOCOLS, evaluate
from feeler.features import FEATURE_SETS
from feeler.models import MODELS, TrainedModel, load_model, make_model, save_model
from feeler.signals import make_windows, read_recording


def _model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", default="mlp", help=f"model ({', '.join(MODELS.names())})")
    p.add_argument(
        "--features", default="paper8", help=f"feature set ({', '.join(FEATURE_SETS.names())})"
    )
    p.add_argument("--pca", type=int, default=None, help="keep this many principal components")
    p.add_argument("--seed", type=int, default=0)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="repeated train/test evaluation of a model on a dataset")
    add_data_options(p)
    _model_options(p)
    p.add_argument(
        "--protocol",
        default="runs",
        choices=PROTOCOLS,
        help="runs: split whole runs (honest, default); paper: random split of windows",
    )
    p.add_argument("--splits", type=int, default=25)
    p.add_argument("--test-size", type=float, default=0.3)
    p.add_argument(
        "--subset",
        action="append",
        default=[],
        metavar="NAME=A,B,...",
        help="also score a subset of classes (repeatable)",
    )
    p.add_argument(
        "--json", default=None, metavar="OUT", help="write the results as JSON ('-': stdout)"
    )
    p.add_argument("--no-progress", action="store_true")
    add_compute_options(p)
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("train", help="train a model on a whole dataset and save it (.skops)")
    add_data_options(p)
    _model_options(p)
    p.add_argument("--out", required=True, help="model file to write (.skops)")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("classify", help="classify the windows of a recording with a saved model")
    p.add_argument("model", help="model file (.skops) from feeler train")
    p.add_argument("recording", help="recording file (.wav, .csv, .npz)")
    p.add_argument("--rate-hz", type=float, default=None)
    p.add_argument("--out", default=None, help="CSV of per-window predictions (default: stdout)")
    p.set_defaults(func=cmd_classify)


def _subsets(items: list[str]) -> dict[str, list[str]]:
    out = {}
    for item in items:
        name, _, members = item.partition("=")
        if not name or not members:
            raise DataError(f"--subset must look like NAME=A,B,..., got {item!r}")
        out[name] = [m.strip() for m in members.split(",") if m.strip()]
    return out


def _model_label(args: argparse.Namespace) -> str:
    """``mlp/paper8``; models that read raw samples (naive Bayes) have no feature set."""
    return args.model if args.model == "naive-bayes" else f"{args.model}/{args.features}"


def cmd_evaluate(args: argparse.Namespace) -> int:
    ds = load(args)
    w = make_windows(ds, window_s=args.window_s, hop_s=args.hop_s, straddle=args.straddle)
    model = make_model(args.model, features=args.features, channels=w.channels, pca=args.pca)
    with (
        backend(args) as where,
        progress(args.splits, f"evaluate ({args.protocol})", enabled=not args.no_progress) as tick,
    ):
        res = evaluate(
            w,
            model,
            protocol=args.protocol,
            n_splits=args.splits,
            test_size=args.test_size,
            seed=args.seed,
            subsets=_subsets(args.subset),
            progress=tick,
        )
    res.info.update(
        model=args.model,
        features=args.features,
        pca=args.pca,
        data=str(args.data),
        channels=list(w.channels),
        rate_hz=w.rate_hz,
        seed=args.seed,
        backend=where["backend"],
        feeler_version=__version__,
    )
    out = res.to_dict()
    label = "random split of windows (paper)" if args.protocol == "paper" else "split by run"
    print(
        f"{_model_label(args)}, {args.window_s:g} s windows, {label}, {args.splits} splits: "
        f"accuracy {100 * res.accuracy_mean:.2f} ± {100 * res.accuracy_std:.2f} % "
        f"({res.n_windows} windows, {res.n_runs} runs)"
    )
    for c, v in sorted(res.per_class_percent().items(), key=lambda kv: -np.nan_to_num(kv[1])):
        print(f"  {c:<20} {v:6.1f} %")
    for name, d in out["subsets"].items():
        print(f"  subset {name}: {100 * d['accuracy_mean']:.2f} ± {100 * d['accuracy_std']:.2f} %")
    dump_json(out, args.json)
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    ds = load(args)
    w = make_windows(ds, window_s=args.window_s, hop_s=args.hop_s, straddle=args.straddle)
    with threadpool_limits(limits=1):  # small dense layers: one BLAS thread is fastest
        est = make_model(
            args.model,
            features=args.features,
            channels=w.channels,
            pca=args.pca,
            random_state=args.seed,
        ).fit(w.X, w.y)
    info = {
        "model": args.model,
        "features": args.features,
        "pca": args.pca,
        "data": str(args.data),
        "n_windows": len(w),
        "n_runs": w.n_runs,
        "feeler_version": __version__,
        "train_accuracy": float(np.mean(est.predict(w.X) == w.y)),
    }
    save_model(
        args.out,
        TrainedModel(
            est, args.window_s, w.rate_hz, w.channels, tuple(str(c) for c in est.classes_), info
        ),
    )
    print(
        f"trained {_model_label(args)} on {len(w)} windows of {args.window_s:g} s "
        f"({len(est.classes_)} classes); saved {args.out}"
    )
    return 0


def cmd_classify(args: argparse.Namespace) -> int:
    tm = load_model(args.model)
    rec = read_recording(args.recording, rate_hz=args.rate_hz)
    if not np.isclose(rec.rate_hz, tm.rate_hz, rtol=1e-6):
        raise DataError(
            f"{args.recording}: rate {rec.rate_hz:g} Hz, the model expects {tm.rate_hz:g} Hz"
        )
    missing = [c for c in tm.channels if c not in rec.channels]
    if (
        missing
        and rec.n_channels == len(tm.channels)
        and all(c.startswith("ch") for c in rec.channels)
    ):
        rec = rec.replace(channels=tm.channels)  # unnamed WAV channels, taken in the model's order
    rec = rec.select(tm.channels)
    unlabelled = rec.replace(segments=(), label="?")
    w = make_windows([unlabelled], window_s=tm.window_s)
    est = tm.estimator
    pred = est.predict(w.X)
    proba = est.predict_proba(w.X) if hasattr(est, "predict_proba") else None
    fh = open(args.out, "w", newline="") if args.out else sys.stdout
    try:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "start_s",
                "end_s",
                "label",
                *(f"p_{c}" for c in (tm.classes if proba is not None else ())),
            ]
        )
        for i, (t, lab) in enumerate(zip(w.start_s, pred, strict=True)):
            row = [f"{t:.3f}", f"{t + tm.window_s:.3f}", lab]
            if proba is not None:
                row += [f"{v:.4f}" for v in proba[i]]
            wr.writerow(row)
    finally:
        if args.out:
            fh.close()
    return 0
