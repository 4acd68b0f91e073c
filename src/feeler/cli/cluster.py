"""``feeler cluster``: unsupervised clustering of a time-ordered window sequence, scored."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from feeler.cli.common import (
    DATA_HELP,
    _csv_list,
    add_command,
    add_data_options,
    check_window_options,
    dump_json,
    progress,
)
from feeler.cli.names import names_of

CLUSTERERS = names_of("feeler.models:CLUSTERERS")
SYNTHETIC_SEQUENCES = names_of("feeler.synth:SYNTHETIC_SEQUENCES")

__all__ = ["main", "register"]

_JSON = """\
  --json: method, k, n_windows, accuracy (a fraction 0..1, best label permutation), ari
  (adjusted Rand index), seconds (fit and predict), data, classes, seed, side_information
  (what the method was told besides the features: [] or ["runs"]), feeler_version; with
  --data PATH also window_s, hop_s, straddle, features, pca, scaling, n_features (the
  features each window has after PCA), n_runs, sequence
  ("interleaved runs" or "recordings in order"); synthetic sets: synthetic (their settings); --repeats N:
  repeats, accuracy_std, ari_std, per_seed; method window: stat_window"""


def _pca(text: str) -> int | str:
    if text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or an integer >= 0, got {text!r}")\
            from None


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub,
        "cluster",
        "cluster a sequence of windows without labels and score it against the truth",
        details="Methods: " + ", ".join(CLUSTERERS) + ". On a dataset whose "
        "runs each hold one terrain, the runs of the classes are interleaved (A1, B1, A2, "
        "...); recordings whose terrain changes inside a run (labels in <run>.labels.csv "
        "sidecars) are taken in order. The labels only score the result: the methods see the "
        "window features in time order and, with --give-runs, each window's run.",
        outputs=_JSON,
        examples=[
            "cluster --data synthetic-textured --method windowless --repeats 5",
            "cluster --data tests/data/borealtc-mini --window-s 0.5 --classes ICE,SNOW "
            "--method hmm --json ice-snow.json",
            "cluster --data drive.wav --window-s 1 --method windowless-hmm",
        ],
    )
    add_data_options(p, window=False, data_help=f"{DATA_HELP}, or a synthetic sequence: "
                     + ", ".join(SYNTHETIC_SEQUENCES))
    p.add_argument(
        "--method", required=True, help=f"clustering method ({', '.join(CLUSTERERS)})"
    )
    p.add_argument(
        "--window-s", type=float, default=None,
        help="window length in seconds (required unless --data is a synthetic sequence: "
        + ", ".join(SYNTHETIC_SEQUENCES) + ")",
    )
    p.add_argument("--hop-s", type=float, default=None,
                   help="time between window starts, s (default: the window length)")
    p.add_argument(
        "--straddle", default="majority", choices=["drop", "majority"],
        help="a window over a terrain change: drop it or give it the majority label",
    )
    p.add_argument("--k", type=int, default=None, help="clusters (default: number of classes)")
    p.add_argument(
        "--classes", type=_csv_list, default=None,
        help="classes to keep, comma separated (default: all)",
    )
    p.add_argument(
        "--give-runs", action="store_true",
        help="tell the method each window's run (no pair or transition across runs). Off by "
        "default: on interleaved runs the run boundaries are the terrain changes",
    )
    p.add_argument("--features", default="paper8", help="feature set of each window")
    p.add_argument(
        "--pca", type=_pca, default="auto",
        help="principal components kept (0: none; default auto: all features when there are "
        "at most 8 — one channel of paper8 — else 2, the paper's)")
    p.add_argument(
        "--scaling", default="log", choices=names_of("feeler.experiments.clustering:SCALINGS"),
        help="compress each feature by a signed log of its median magnitude before "
        "standardising (log, the default), or standardise the raw values (standard)")
    p.add_argument(
        "--stat-window", type=int, default=10,
        help="samples per window of the 'window' method (its statistics window)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.add_argument(
        "--repeats", type=int, default=1,
        help="repeat with seeds seed … seed+N-1 (a new synthetic sequence each time; on a "
        "dataset, new method seeds) and report mean and standard deviation",
    )
    p.add_argument(
        "--json", default=None, metavar="OUT", help="write the result as JSON ('-': stdout)"
    )
    p.set_defaults(func=cmd_cluster, output_files=("json",))


def cmd_cluster(args: argparse.Namespace) -> int:
    from feeler.experiments.clustering import ClusterConfig, run_cell

    check_window_options(args)
    cfg = ClusterConfig(
        data=str(args.data), method=args.method, window_s=args.window_s, hop_s=args.hop_s,
        straddle=args.straddle, k=args.k, classes=tuple(args.classes) if args.classes else None,
        features=args.features, pca=args.pca, scaling=args.scaling,
        stat_window=args.stat_window, seed=args.seed,
        repeats=args.repeats, give_runs=args.give_runs, data_format=args.format,
        channels=tuple(args.channels) if args.channels else None, rate_hz=args.rate_hz,
        topics=tuple(args.topics) if args.topics else None, resample_hz=args.resample_hz,
        labels_topic=args.labels_topic,
    )
    with progress(cfg.repeats, "seeds", enabled=cfg.repeats > 1) as tick:
        rec = run_cell(cfg, progress=tick)
    out = rec.numbers
    spread = f" ± {100 * out['accuracy_std']:.2f}" if cfg.repeats > 1 else ""
    print(
        f"{cfg.method}, k={out['k']}, {out['n_windows']} windows of {cfg.data}"
        f"{f', {cfg.repeats} seeds' if cfg.repeats > 1 else ''}: accuracy "
        f"{100 * out['accuracy']:.2f}{spread} %, ARI {out['ari']:.3f}, {out['seconds']:.3f} s",
        file=sys.stderr if args.json == "-" else sys.stdout,
    )
    dump_json(rec.to_dict(), args.json)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``feeler cluster`` on its own (for tests and ``python -m``); 2 on bad input."""
    from feeler.cli.main import main as feeler_main

    return feeler_main(["cluster", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
