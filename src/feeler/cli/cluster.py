"""``feeler cluster``: unsupervised clustering of a time-ordered window sequence, scored."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from feeler import __version__
from feeler.cli.common import _csv_list, add_data_options, dump_json, load
from feeler.errors import FeelerError, ParameterError
from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    SWITCHING,
    compare_methods,
    dataset_switching_data,
    switching_data,
)

__all__ = ["main", "register"]

#: ``--data`` value that runs on the synthetic fast-switching sequence instead of a dataset.
SYNTHETIC = "synthetic-switching"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "cluster",
        help="cluster a sequence of windows without labels (windowless, gmm, kmeans, hmm, window)",
    )
    add_data_options(p, window=False)
    p.add_argument(
        "--method", required=True, help=f"clustering method ({', '.join(CLUSTERING_METHODS)})"
    )
    p.add_argument(
        "--window-s", type=float, default=None,
        help="window length in seconds (required unless --data synthetic-switching)",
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
        "--json", default=None, metavar="OUT", help="write the result as JSON ('-': stdout)"
    )
    p.set_defaults(func=cmd_cluster)


def cmd_cluster(args: argparse.Namespace) -> int:
    CLUSTERING_METHODS.get(args.method)  # unknown name: ParameterError listing the valid ones
    info: dict = {}
    if args.data == SYNTHETIC:
        X, z, groups = switching_data(seed=args.seed)
        classes = ["state0", "state1"]
        info["synthetic"] = {k: list(v) if isinstance(v, tuple) else v for k, v in
                             SWITCHING.items()}
    else:
        if args.window_s is None:
            raise ParameterError(f"--window-s is required with --data PATH (not {SYNTHETIC})")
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
    k = len(classes) if args.k is None else args.k
    params = {"window": {"window": args.stat_window}}
    (row,) = compare_methods(X, z, methods=[args.method], k=k, groups=groups, seed=args.seed,
                             params=params)
    out = {
        **row,
        "n_windows": row.pop("n_samples"),
        "data": str(args.data),
        "classes": classes,
        "seed": args.seed,
        **info,
        "feeler_version": __version__,
    }
    if args.method == "window":
        out["stat_window"] = args.stat_window
    print(
        f"{args.method}, k={k}, {out['n_windows']} windows of {args.data}: accuracy "
        f"{100 * out['accuracy']:.2f} %, ARI {out['ari']:.3f}, {out['seconds']:.3f} s"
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
