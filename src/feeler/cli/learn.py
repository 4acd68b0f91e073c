"""``feeler evaluate``, ``feeler train`` and ``feeler classify``."""

from __future__ import annotations

import argparse
import csv
import sys
from typing import TYPE_CHECKING

from feeler import __version__
from feeler._files import atomic_path, atomic_write
from feeler._validation import check_int, check_real
from feeler.cli.common import (
    _csv_list,
    add_bag_options,
    add_command,
    add_compute_options,
    add_data_options,
    backend,
    check_jobs,
    check_window_options,
    dump_json,
    load,
    match_model,
    progress,
    require_classes,
)
from feeler.cli.names import names_of
from feeler.errors import DataError, ParameterError

if TYPE_CHECKING:
    from feeler.signals import WindowSet

# numpy, scikit-learn and the data readers are imported by the commands that use them, so
# that building the parsers (every ``--help``) imports none of them.


def _model_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", default="mlp",
                   help=f"model ({', '.join(names_of('feeler.models:MODELS'))})")
    p.add_argument("--features", default="paper8",
                   help=f"feature set ({', '.join(names_of('feeler.features:FEATURE_SETS'))})")
    p.add_argument(
        "--pca", type=int, default=None,
        help="keep this many principal components of the features (default: all features)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed of splits and model")


_EVALUATE_JSON = """\
  --json: accuracy_mean, accuracy_std (fractions 0..1 over the splits), accuracies (one per
  split), accuracy_worst, train_accuracy_mean, train_accuracy_min, train_accuracies,
  split_accuracies ([{split, test, train, members_refit, members_dropped}] per split),
  members_refit and members_dropped (totals over the splits: members of the feeler model's
  vote refitted with safer settings or left out because they fitted their training windows
  no better than a constant), classes, confusion_percent (rows: true class, sum to 100),
  confusion_counts, per_class_percent ({class: percent}), subsets ({name: {accuracy_mean,
  accuracy_std}}), protocol, window_s, n_splits, n_windows, n_runs, fits_not_converged,
  fit_seconds_mean (s per fit), predict_us_per_window (µs per test window); with --smooth,
  smoothing ({method, smoothed_accuracy_mean, smoothed_accuracy_std, smoothed_accuracies,
  switch_rate_mean, switch_rate_learned, switch_latency_windows,
  switch_latency_windows_unsmoothed, switch_changes, switch_missed,
  switch_missed_unsmoothed}); and the
  run's settings (model, features, pca, data, channels, rate_hz, seed, backend,
  feeler_version)"""


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub, "evaluate", "repeated train/test evaluation of a model on a dataset",
        details="Prints the mean accuracy in percent and the accuracy of each class.",
        outputs=_EVALUATE_JSON,
        examples=["evaluate --data tests/data/borealtc-mini --window-s 1.7 --splits 5",
                  "evaluate --data rod --window-s 1 --protocol paper --json eval.json"],
    )
    add_data_options(p)
    _model_options(p)
    p.add_argument(
        "--protocol",
        default="runs",
        choices=names_of("feeler.evaluation:PROTOCOLS"),
        help="runs: split whole runs (honest); paper: random split of windows",
    )
    p.add_argument("--splits", type=int, default=25, help="repeated splits")
    p.add_argument(
        "--smooth", default=None, choices=names_of("feeler.evaluation:SMOOTHERS"),
        help="also score after causal smoothing along each test run (an HMM forward filter "
        "with a sticky transition), reported apart from the per-window accuracy "
        "(default: none)",
    )
    p.add_argument(
        "--switch-rate", type=float, default=None,
        help="terrain change probability per window for --smooth (default: learned from the "
        "training runs)",
    )
    p.add_argument("--test-size", type=float, default=0.3, help="fraction held out per split")
    p.add_argument(
        "--subset",
        action="append",
        default=[],
        metavar="NAME=A,B,...",
        help="also score a subset of classes (repeatable; default: none)",
    )
    p.add_argument(
        "--json", default=None, metavar="OUT", help="write the results as JSON ('-': stdout)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_compute_options(p)
    p.set_defaults(func=cmd_evaluate, output_files=("json",))

    p = add_command(
        sub, "train", "train a model on a whole dataset and save it (.skops)",
        details="The model file remembers the window length, rate, channels and classes; "
        "classify refuses a recording that differs.",
        examples=["train --data rod --window-s 1 --out rod.skops"],
    )
    add_data_options(p)
    _model_options(p)
    p.add_argument("--out", required=True, help="model file to write (.skops)")
    p.set_defaults(func=cmd_train, output_files=("out",))

    p = add_command(
        sub, "classify", "classify the windows of a recording with a saved model",
        details="The recording must have the model's rate and channels (same names, or as "
        "many unnamed WAV channels).",
        outputs="  CSV columns: start_s, end_s, label, then p_<class> per class (probabilities)",
        examples=["classify rod.skops rod/grass/run00.wav",
                  "classify imu.skops imu_07.csv --channels az --out pred.csv",
                  "classify imu.skops drive.bag --topic /imu/data --resample-hz 100"],
    )
    p.add_argument("model", help="model file (.skops) from feeler train")
    p.add_argument("recording", help="recording (.wav, .csv, .npz, .mcap, .bag, .db3, or a "
                   "ROS 2 bag folder)")
    p.add_argument("--channels", type=_csv_list, default=None,
                   help="channels of the recording to use, comma separated (default: all)")
    p.add_argument("--rate-hz", type=float, default=None,
                   help="rate of a CSV file without a time column (default: read from the file)")
    add_bag_options(p)
    p.add_argument("--out", default=None, help="CSV of per-window predictions (default: stdout)")
    p.set_defaults(func=cmd_classify, output_files=("out",))


def _subsets(items: list[str]) -> dict[str, list[str]]:
    out = {}
    for item in items:
        name, _, members = item.partition("=")
        if not name or not members:
            raise ParameterError(f"--subset must look like NAME=A,B,..., got {item!r}")
        out[name] = [m.strip() for m in members.split(",") if m.strip()]
    return out


# models that read raw samples: no feature set, no PCA
_RAW_MODELS = ("naive-bayes", "minirocket")


def _model_label(args: argparse.Namespace) -> str:
    """``mlp/paper8``; models that read raw samples (naive Bayes) have no feature set."""
    if args.model in _RAW_MODELS:
        return args.model
    return "feeler/multiband" if args.model == "feeler" else f"{args.model}/{args.features}"


def _check_pca(args: argparse.Namespace, w: WindowSet) -> None:
    """``--pca`` between 1 and the number of features (and of windows)."""
    if args.pca is None:
        return
    if args.model in _RAW_MODELS:
        raise ParameterError(f"--pca does not apply to {args.model} (it reads raw samples)")
    from feeler.features import FeatureExtractor

    fx = FeatureExtractor(args.features, channels=list(w.channels)).fit(w.X[:64])
    n_features = len(fx.get_feature_names_out())
    limit = min(n_features, len(w))
    if not 1 <= args.pca <= limit:
        raise ParameterError(
            f"pca must be between 1 and {limit} ({n_features} features: {args.features} on "
            f"{len(w.channels)} channel(s); {len(w)} windows), got {args.pca}"
        )


def _windows(args: argparse.Namespace, command: str) -> WindowSet:
    """Checked options, the dataset's windows, at least two classes, a valid ``--pca``."""
    from feeler.signals import make_windows

    check_window_options(args)
    check_jobs(args)
    ds = load(args)
    require_classes(ds, command)
    w = make_windows(ds, window_s=args.window_s, hop_s=args.hop_s, straddle=args.straddle)
    require_classes(ds, f"{command} ({args.window_s:g} s windows)", classes=w.classes)
    _check_pca(args, w)
    return w


def cmd_evaluate(args: argparse.Namespace) -> int:
    import numpy as np

    from feeler.evaluation import evaluate
    from feeler.models import make_model

    check_int("splits", args.splits, low=1)
    check_real("test_size", args.test_size, low=0, high=1, low_open=True, high_open=True)
    subsets = _subsets(args.subset)
    w = _windows(args, "evaluate")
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
            subsets=subsets,
            progress=tick,
            smooth=args.smooth,
            switch_rate=args.switch_rate,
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
        f"({res.n_windows} windows, {res.n_runs} runs); worst split {res.worst_split + 1}: "
        f"{100 * out['accuracy_worst']:.2f} % (trained to "
        f"{100 * res.train_accuracies[res.worst_split]:.2f} %)"
    )
    if out["members_refit"] or out["members_dropped"]:
        print(
            f"  guard: {out['members_refit']} vote member(s) refitted with safer settings and "
            f"{out['members_dropped']} left out, over {args.splits} splits (see the warnings)"
        )
    print(
        f"  fit {out['fit_seconds_mean']:.3g} s per split, "
        f"predict {out['predict_us_per_window']:.3g} µs per window"
    )
    if "smoothing" in out:
        sm = out["smoothing"]
        lat, raw = sm["switch_latency_windows"], sm["switch_latency_windows_unsmoothed"]
        print(
            f"  smoothed ({sm['method']}, switch rate {sm['switch_rate_mean']:.3g} per window): "
            f"accuracy {100 * sm['smoothed_accuracy_mean']:.2f} ± "
            f"{100 * sm['smoothed_accuracy_std']:.2f} %; switch latency "
            f"{'n/a' if lat is None else f'{lat:.2f}'} windows "
            f"(unsmoothed {'n/a' if raw is None else f'{raw:.2f}'}; {sm['switch_changes']} "
            f"changes, {sm['switch_missed']} missed)"
        )
    for c, v in sorted(res.per_class_percent().items(), key=lambda kv: -np.nan_to_num(kv[1])):
        print(f"  {c:<20} {v:6.1f} %")
    for name, d in out["subsets"].items():
        print(f"  subset {name}: {100 * d['accuracy_mean']:.2f} ± {100 * d['accuracy_std']:.2f} %")
    dump_json(out, args.json)
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    import numpy as np
    from threadpoolctl import threadpool_limits

    from feeler.models import TrainedModel, make_model, save_model

    w = _windows(args, "train")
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
        "topics": list(args.topics) if args.topics else None,
        "labels_topic": args.labels_topic,
    }
    model = TrainedModel(
        est, args.window_s, w.rate_hz, w.channels, tuple(str(c) for c in est.classes_), info
    )
    with atomic_path(args.out) as tmp:
        save_model(tmp, model)
    print(
        f"trained {_model_label(args)} on {len(w)} windows of {args.window_s:g} s "
        f"({len(est.classes_)} classes); saved {args.out}"
    )
    return 0


def cmd_classify(args: argparse.Namespace) -> int:
    from feeler.models import load_model
    from feeler.signals import make_windows, read_recording

    tm = load_model(args.model)
    if len(tm.classes) < 2:
        raise DataError(
            f"{args.model}: a model of one class ({', '.join(tm.classes)}) cannot classify; "
            "train it on at least two"
        )
    rec = read_recording(args.recording, rate_hz=args.rate_hz, topics=args.topics,
                         resample_hz=args.resample_hz, labels_topic=args.labels_topic)
    rec = match_model(rec, tm, args.recording, args.model, channels=args.channels)
    unlabelled = rec.replace(segments=(), label="?")
    w = make_windows([unlabelled], window_s=tm.window_s)
    est = tm.estimator
    pred = est.predict(w.X)
    proba = est.predict_proba(w.X) if hasattr(est, "predict_proba") else None
    classes = [str(c) for c in getattr(est, "classes_", tm.classes)]
    if proba is not None and proba.shape[1] != len(classes):
        raise DataError(
            f"{args.model}: the model gives {proba.shape[1]} probabilities for "
            f"{len(classes)} classes; the file is inconsistent"
        )
    rows = [["start_s", "end_s", "label", *(f"p_{c}" for c in (classes if proba is not None
                                                                 else ()))]]
    for i, (t, lab) in enumerate(zip(w.start_s, pred, strict=True)):
        row = [f"{t:.3f}", f"{t + tm.window_s:.3f}", lab]
        if proba is not None:
            row += [f"{v:.4f}" for v in proba[i]]
        rows.append(row)
    if args.out is None:
        csv.writer(sys.stdout).writerows(rows)
    else:
        with atomic_write(args.out, newline="") as fh:
            csv.writer(fh).writerows(rows)
    return 0
