"""``feeler cluster``: unsupervised clustering of a time-ordered window sequence, scored."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from feeler import __version__
from feeler.cli.common import _csv_list, add_data_options, dump_json, load
from feeler.errors import FeelerError, ParameterError
from feeler.evaluation.clustering import (
    CLUSTERING_METHODS,
    SWITCHING,
    compare_methods,
    dataset_switching_data,
    recording_switching_data,
    switching_data,
)
from feeler.signals import load_dataset
from feeler.synth import synth_rod_sequence

__all__ = ["ROD_PAIRS", "clustering_table", "main", "register", "rod_switching_data"]

#: The three surface pairs of the paper's Table II.
ROD_PAIRS = (
    ("terrazzo", "tiled_linoleum"),
    ("untiled_linoleum", "tiled_linoleum"),
    ("computer_room", "carpet"),
)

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


def rod_switching_data(
    *,
    surfaces: tuple[str, str] = ROD_PAIRS[0],
    n_stretches: int = 24,
    mean_stretch_s: float = 4.0,
    window_s: float = 0.5,
    seed: int = 0,
    pca: int | None = 2,
):
    """(b) The rod simulator driven over two surfaces in alternation, as ``(X, z, groups)``.

    One continuous drive (:func:`~feeler.synth.synth_rod_sequence`, 4 kHz, 0.7 m/s) of
    ``n_stretches`` stretches alternating between the two surfaces, each lasting
    ``0.5 + Exp(mean_stretch_s - 0.5)`` seconds; then
    :func:`~feeler.evaluation.clustering.recording_switching_data` (``window_s`` windows,
    paper-8 → standardise → PCA). ``z`` is 0 for ``surfaces[0]``, 1 for ``surfaces[1]``.
    """
    if not mean_stretch_s > 0.5:
        raise ParameterError(f"mean_stretch_s must be > 0.5, got {mean_stretch_s!r}")
    rng = np.random.default_rng(seed)
    durs = 0.5 + rng.exponential(mean_stretch_s - 0.5, size=n_stretches)
    first = int(rng.integers(2))
    items = [(surfaces[(first + i) % 2], float(d)) for i, d in enumerate(durs)]
    rec = synth_rod_sequence(items, rng=int(rng.integers(2**31)))
    return recording_switching_data(rec, classes=surfaces, window_s=window_s, pca=pca)


def clustering_table(
    *,
    seed: int = 0,
    quick: bool = False,
    borealtc: str | None = None,
    borealtc_classes: Sequence[str] = ("ICE", "SNOW"),
    borealtc_window_s: float = 0.5,
) -> list[dict[str, Any]]:
    """All methods × the synthetic switching set, the rod sets (and BorealTC if a path is given).

    Settings: ``SWITCHING`` (2000 samples, mean stay 20, separation 2, noise (1, 2.5)); the rod
    simulator over each pair of :data:`ROD_PAIRS` (24 stretches of 0.5 + Exp(3.5) s, 0.5 s
    windows, paper-8 → standardise → PCA 2); BorealTC runs of ``borealtc_classes`` interleaved
    (``borealtc_window_s`` windows, paper-8 → PCA 2, groups = runs). ``quick`` uses 500
    synthetic samples, the first rod pair with 10 stretches and 2 windowless restarts. Rows are
    :func:`~feeler.evaluation.compare_methods` dicts plus ``data``.
    """
    methods = CLUSTERING_METHODS.names()
    params = {"windowless": {"n_restarts": 2}} if quick else {}
    sets = {
        "synthetic-switching": switching_data(seed=seed, **({"n_samples": 500} if quick else {}))
    }
    for pair in ROD_PAIRS[:1] if quick else ROD_PAIRS:
        sets["rod-" + ",".join(pair)] = rod_switching_data(
            surfaces=pair, seed=seed, n_stretches=10 if quick else 24
        )
    if borealtc is not None:
        sets["borealtc-" + ",".join(borealtc_classes)] = dataset_switching_data(
            load_dataset(borealtc), classes=borealtc_classes, window_s=borealtc_window_s
        )
    rows = []
    for name, (X, z, g) in sets.items():
        for row in compare_methods(X, z, methods=methods, k=2, groups=g, seed=seed, params=params):
            rows.append({"data": name, **row})
    return rows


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
