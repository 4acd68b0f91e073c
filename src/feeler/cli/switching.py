"""``feeler sim switching``: the switching benchmark over every pair of the rod's surfaces."""

from __future__ import annotations

import argparse
import sys

from feeler.cli.common import (
    _csv_list,
    add_command,
    backend,
    check_jobs,
    dump_json,
    progress,
)
from feeler.cli.names import defaults_of, names_of
from feeler.cli.rod_tables import parse_seeds, parse_speeds

__all__ = ["cmd_switching", "register_switching"]


def register_switching(sim_subparsers: argparse._SubParsersAction) -> None:
    """Add ``switching`` to the ``feeler sim`` sub-commands."""
    d = defaults_of("feeler.experiments.switching:SwitchingBenchmarkConfig")
    p = add_command(
        sim_subparsers,
        "switching",
        "unsupervised learning on fast switching: every pair of the rod's surfaces",
        details="For every pair of surfaces and seed, the rod simulator drives one recording "
        "that alternates between the two, each stay uniform in --stay-s; the drive is cut "
        "into windows of each --windows-s length (paper-8 → signed log → standardise, all "
        "features kept unless --pca) and every method groups the windows into two clusters "
        "without labels. Accuracy is under the best label permutation; a supervised QDA on "
        "the same windows (5 contiguous folds) is each pair's ceiling. Prints the mean per "
        "method and the goals: the recommended method beats EM-GMM and the HMM on >= 80 % of "
        "pairs, is never below 0.6 where the ceiling is >= 0.9, and windowless-hmm >= "
        "windowless on >= 80 % of pairs. About 15 min on two cores for the defaults.",
        outputs="  --json: rows (pair, seed, window_s, n_windows, n_switches, ceiling, accuracy "
        "per method),\n  pairs (pair, ceiling, accuracy: means over seeds and windows), "
        "mean_accuracy, mean_ceiling,\n  by_window, goals, variants, recommended, config, "
        "provenance",
        examples=["sim switching --json switching.json",
                  "sim switching --surfaces carpet,computer_room,wood --seeds 100 "
                  "--windows-s 0.25"],
    )
    p.add_argument("--surfaces", type=_csv_list, default=None, metavar="A,B,...",
                   help="surfaces whose every pair is run (default: the paper's ten)")
    p.add_argument("--seeds", type=parse_seeds, default=d.seeds, metavar="SEEDS",
                   help="seeds, e.g. 0-2 (default 0-2)")
    p.add_argument("--windows-s", type=parse_speeds, default=d.windows_s, metavar="W,...",
                   help="window lengths, s (default 0.25,0.5)")
    p.add_argument("--stay-s", type=parse_speeds, default=d.stay_s, metavar="LOW,HIGH",
                   help="each stay is uniform in LOW..HIGH s (default 1.5,5)")
    p.add_argument("--stays", type=int, default=d.n_stays,
                   help=f"stays per drive (default {d.n_stays})")
    p.add_argument("--methods", type=_csv_list, default=d.variants, metavar="M,...",
                   help=f"methods (of {', '.join(d.variants)}; default all)")
    p.add_argument("--recommended", default=d.recommended,
                   help=f"the method the goals are checked for (default {d.recommended})")
    p.add_argument("--scaling", default=d.scaling, choices=names_of("feeler.experiments.clustering:SCALINGS"),
                   help="feature scaling before standardising (default log)")
    p.add_argument("--pca", type=int, default=0,
                   help="principal components kept (default 0: all features)")
    p.add_argument("--jobs", type=int, default=None, help="parallel jobs (default: all cores)")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="write the record as JSON ('-': stdout)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_switching, output_files=("json",), dask=None, dask_local=None)


def cmd_switching(args: argparse.Namespace) -> int:
    from feeler.experiments.switching import SwitchingBenchmarkConfig, run_switching_benchmark

    check_jobs(args)
    d = SwitchingBenchmarkConfig()
    cfg = SwitchingBenchmarkConfig(
        surfaces=tuple(args.surfaces or d.surfaces), windows_s=tuple(args.windows_s),
        seeds=tuple(args.seeds), stay_s=tuple(args.stay_s), n_stays=args.stays,
        variants=tuple(args.methods), recommended=args.recommended, scaling=args.scaling,
        pca=args.pca or None,
    )
    with backend(args), progress(len(cfg.pairs) * len(cfg.seeds), "drives",
                                 enabled=not args.no_progress) as tick:
        rec = run_switching_benchmark(cfg, progress=tick)
    n = rec.numbers
    out = sys.stderr if args.json == "-" else sys.stdout
    print(f"{len(n['pairs'])} pairs × {len(cfg.seeds)} seeds × {len(cfg.windows_s)} windows; "
          f"supervised ceiling {100 * n['mean_ceiling']:.1f} %", file=out)
    for v, a in n["mean_accuracy"].items():
        print(f"  {v}: {'—' if a is None else f'{100 * a:.1f} %'}", file=out)
    for name, value in n["goals"].items():
        shown = f"{100 * value:.0f} % of pairs" if isinstance(value, float) else value
        print(f"  {name}: {shown}", file=out)
    dump_json(rec.to_dict(), args.json)
    return 0
