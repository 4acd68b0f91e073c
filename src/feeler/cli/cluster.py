"""``feeler cluster``: unsupervised clustering of a time-ordered window sequence, scored."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from feeler import __version__
from feeler.cli.common import _csv_list, add_data_options, dump_json, load
from feeler.errors import FeelerError, ParameterError
from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    SYNTHETIC_SETS,
    compare_methods,
    dataset_switching_data,
    switching_data,
)

__all__ = ["main", "register"]



def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "cluster",
        help="cluster a sequence of windows without labels (windowless[-linear|-knn|-hmm], gmm, "
        "kmeans, hmm, window)",
    )
    add_data_options(p, window=False)
    p.add_argument(
        "--method", required=True, help=f"clustering method ({', '.join(CLUSTERING_METHODS)})"
    )
    p.add_argument(
        "--window-s", type=float, default=None,
        help="window length in seconds (required unless --data is a synthetic sequence: "
        + ", ".join(SYNTHETIC_SETS) + ")",
    )
    p.add_argument("--hop-s", type=float, default=None, help="hop between windows")
    p.add_argument("--k", type=int, default=None, help="clusters (default: number of classes)")
    p.add_argument(
        "--classes", type=_csv_list, default=None,
        help="classes whose runs are interleaved, comma separated (default: all)",
    )
    p.add_argument("--features", default="paper8", help="feature set of each window")
    p.add_argument("--pca", type=int, default=2, help="principal components kept (0: none)")
    p.add_argument(
        "--stat-window", type=int, default=10,
        help="samples per window of the 'window' method (its statistics window)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--repeats", type=int, default=1,
        help="repeat with seeds seed … seed+N-1 (a new synthetic sequence each time; on a "
        "dataset, new method seeds) and report mean and standard deviation",
    )
    p.add_argument(
        "--json", default=None, metavar="OUT", help="write the result as JSON ('-': stdout)"
    )
    p.set_defaults(func=cmd_cluster)


def _sequence(args: argparse.Namespace, seed: int, info: dict):
    """``(X, z, groups, classes)`` of ``--data``; fills ``info`` with how it was made."""
    if args.data in SYNTHETIC_SETS:
        X, z, groups = switching_data(seed=seed, preset=args.data)
        info["synthetic"] = {k: list(v) if isinstance(v, tuple) else v for k, v in
                             SYNTHETIC_SETS[args.data].items()}
        return X, z, groups, ["state0", "state1"]
    if args.window_s is None:
        raise ParameterError(
            f"--window-s is required with --data PATH (not {', '.join(SYNTHETIC_SETS)})"
        )
    if args.pca is not None and args.pca < 0:
        raise ParameterError(f"--pca must be >= 0, got {args.pca}")
    ds = load(args)
    classes = list(args.classes) if args.classes else ds.classes
    X, z, groups = dataset_switching_data(
        ds, classes=classes, window_s=args.window_s, hop_s=args.hop_s,
        features=args.features, pca=args.pca or None,
    )
    info.update(window_s=args.window_s, features=args.features, pca=args.pca or None,
                n_runs=len(set(groups.tolist())))
    return X, z, groups, classes


def cmd_cluster(args: argparse.Namespace) -> int:
    CLUSTERING_METHODS.get(args.method)  # unknown name: ParameterError listing the valid ones
    if args.repeats < 1:
        raise ParameterError(f"--repeats must be >= 1, got {args.repeats}")
    info: dict = {}
    params = {"window": {"window": args.stat_window}}
    runs = []
    seq = None
    for seed in range(args.seed, args.seed + args.repeats):
        if seq is None or args.data in SYNTHETIC_SETS:  # a recorded dataset is loaded once
            seq = _sequence(args, seed, info)
        X, z, groups, classes = seq
        k = len(classes) if args.k is None else args.k
        (row,) = compare_methods(X, z, methods=[args.method], k=k, groups=groups, seed=seed,
                                 params=params)
        runs.append(row)
    row = dict(runs[0])
    for key in ("accuracy", "ari", "seconds"):
        row[key] = float(np.mean([r[key] for r in runs]))
    out = {
        **row,
        "n_windows": row.pop("n_samples"),
        "data": str(args.data),
        "classes": classes,
        "seed": args.seed,
        **info,
        "feeler_version": __version__,
    }
    if args.repeats > 1:
        out.update(
            repeats=args.repeats,
            accuracy_std=float(np.std([r["accuracy"] for r in runs])),
            ari_std=float(np.std([r["ari"] for r in runs])),
            per_seed=[{"seed": args.seed + i, **{key: r[key] for key in ("accuracy", "ari",
                      "seconds")}} for i, r in enumerate(runs)],
        )
    if args.method == "window":
        out["stat_window"] = args.stat_window
    spread = f" ± {100 * out['accuracy_std']:.2f}" if args.repeats > 1 else ""
    print(
        f"{args.method}, k={out['k']}, {out['n_windows']} windows of {args.data}"
        f"{f', {args.repeats} seeds' if args.repeats > 1 else ''}: accuracy "
        f"{100 * out['accuracy']:.2f}{spread} %, ARI {out['ari']:.3f}, {out['seconds']:.3f} s"
    )
    dump_json(out, args.json)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``feeler cluster`` on its own (for tests and ``python -m``); 2 on bad input."""
    parser = argparse.ArgumentParser(prog="feeler")
    sub = parser.add_subparsers(dest="command", required=True)
    register(sub)
    args = parser.parse_args(["cluster", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args.func(args) or 0)
    except FeelerError as exc:
        print(f"feeler: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
