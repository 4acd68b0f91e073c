"""``feeler reproduce giguere2009 | crunchbot2011 | all``."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Callable
from typing import Any

from feeler._files import output_dir
from feeler._validation import check_int
from feeler.cli.common import FORMATS, _csv_list, add_compute_options, backend, check_jobs
from feeler.errors import ParameterError

PAPERS = ("giguere2009", "crunchbot2011")


def _seconds_list(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        values = ()
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise argparse.ArgumentTypeError(
            f"expected window lengths in seconds > 0, comma separated, got {text!r}"
        )
    return values


LAYOUT = """\
output (the same for one paper and for all):
  OUT/<paper>/report.md, report.html   the report: each table beside the paper's numbers
  OUT/<paper>/results.json             every number of the report (accuracies are fractions)
  OUT/<paper>/*.png                    the report's figures
  giguere2009: confusion.png, pca.png, signals.png, phase.png, trajectory.png (contour
  following); crunchbot2011: trace.png, distance.png, window_accuracy.png. A run that fails
  or is interrupted removes the folders it created (a finished paper's folder stays)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "reproduce",
        help="reproduce a paper's experiments and write a report",
        description="reproduce a paper's experiments and write a report\n\nRuns the paper's "
        "experiments on the built-in synthetic data (giguere2009 also on your recordings\n"
        "with --data) and writes a report folder per paper.",
        epilog=f"{LAYOUT}\n\nexamples:\n  feeler reproduce all --out report\n"
        "  feeler reproduce giguere2009 --data tests/data/borealtc-mini --windows-s 1.7 --quick",
    )
    p.add_argument("paper", choices=[*PAPERS, "all"], help="which paper, or both")
    p.add_argument(
        "--data", default=None,
        help="giguere2009: your recordings instead of the built-in synthetic data "
        "(default: synthetic)",
    )
    p.add_argument("--format", default="auto", choices=FORMATS, help="layout of --data")
    p.add_argument("--channels", type=_csv_list, default=None,
                   help="channels of --data to use, comma separated (default: all)")
    p.add_argument("--out", default="report", help="report folder, one sub-folder per paper")
    p.add_argument("--quick", action="store_true", help="small data and few splits: a smoke run")
    p.add_argument("--splits", type=int, default=None, help="repeats per protocol (default 25)")
    p.add_argument(
        "--windows-s",
        type=_seconds_list,
        default=None,
        metavar="S,S,...",
        help="window lengths, comma separated (giguere2009 default 1,4; crunchbot2011: the "
        "accuracy sweep, default 0.01,0.02,0.05,0.1,0.2,0.5,1)",
    )
    p.add_argument("--seed", type=int, default=0, help="root random seed")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_compute_options(p)
    p.set_defaults(func=cmd_reproduce, output_dirs=("out",))


class _Bars:
    """Progress bars for the library's ``progress(description, total)`` protocol."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.bar: Any = None  # a tqdm bar while a stage runs

    def __call__(self, desc: str, total: int) -> Callable[[int], None]:
        self.close()
        if not self.enabled:
            return lambda n=1: None
        from tqdm import tqdm

        self.bar = tqdm(total=total, desc=desc, file=sys.stderr, leave=False, dynamic_ncols=True)
        return self.bar.update

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _config(cfg_cls, args: argparse.Namespace):
    """The paper's configuration (``quick()`` with ``--quick``) with the command-line changes."""
    changes: dict = {"seed": args.seed}
    if args.splits is not None:
        changes["n_splits"] = args.splits
    if args.windows_s is not None:
        changes["windows_s"] = args.windows_s
    return cfg_cls.quick(**changes) if args.quick else cfg_cls(**changes)


def _run_crunchbot2011(args: argparse.Namespace, out: str, bars: _Bars) -> None:
    from feeler.reproduce import crunchbot2011

    cfg = _config(crunchbot2011.Crunchbot2011Config, args)
    with backend(args), contextlib.closing(bars):
        res = crunchbot2011.run(out, config=cfg, progress=bars)
    _written("crunchbot2011", out, res)
    for model, d in res["distance"]["models"].items():
        se = d["std_error_mm"]
        per = ", ".join(f"{se[str(k + 1)]:.2f}" for k in range(res["distance"]["n_whiskers"]))
        print(f"  distance {model:<9} s.e. {per} mm; combined {se['combined']:.2f} mm")


def _run_giguere2009(args: argparse.Namespace, out: str, bars: _Bars) -> None:
    from feeler.reproduce import giguere2009

    cfg = _config(giguere2009.Giguere2009Config, args)
    with backend(args), contextlib.closing(bars):
        res = giguere2009.run(
            out,
            data=args.data,
            data_format=args.format,
            channels=args.channels,
            config=cfg,
            progress=bars,
        )
    _written("giguere2009", out, res)
    for key, d in res["table1"].items():
        mean, std = 100 * d["accuracy_mean"], 100 * d["accuracy_std"]
        print(f"  paper8 {key:<10} {mean:5.1f} ± {std:.1f} %")
    if "contour" in res:
        c = res["contour"]["result"]
        print(
            f"  contour    {c['loops']} loops, lost: {c['lost']}, on track: left "
            f"{100 * c['left_on_track']:.1f} %, right {100 * c['right_on_track']:.1f} %"
        )


def _written(paper: str, out: str, res: dict) -> None:
    print(
        f"{paper}: report written to {out}/report.md and {out}/report.html ({res['seconds']:.0f} s)"
    )


def cmd_reproduce(args: argparse.Namespace) -> int:
    papers = PAPERS if args.paper == "all" else (args.paper,)
    if args.paper == "crunchbot2011" and args.data is not None:
        raise ParameterError(
            "--data is not supported by crunchbot2011 (it runs on synthetic whiskers), "
            f"got --data {args.data}"
        )
    if args.splits is not None:
        check_int("splits", args.splits, low=1)
    check_jobs(args)
    runners = {"giguere2009": _run_giguere2009, "crunchbot2011": _run_crunchbot2011}
    # Folders this run creates are removed if it fails: a paper's folder whole, the top
    # folder while empty (a paper that finished keeps its report).
    with output_dir(args.out, keep_partial=True) as top:
        for paper in papers:
            with output_dir(top / paper) as out:
                runners[paper](args, str(out), _Bars(enabled=not args.no_progress))
    return 0
