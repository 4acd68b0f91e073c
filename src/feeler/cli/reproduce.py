"""``feeler reproduce giguere2009 | crunchbot2011 | all``."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable

from tqdm import tqdm

from feeler.cli.common import add_compute_options, backend
from feeler.errors import ParameterError

PAPERS = ("giguere2009", "crunchbot2011")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="reproduce a paper's experiments and write a report")
    p.add_argument("paper", choices=[*PAPERS, "all"])
    p.add_argument(
        "--data", default=None, help="your recordings instead of the built-in synthetic data"
    )
    p.add_argument("--format", default="auto", choices=["auto", "folder", "borealtc"])
    p.add_argument("--channels", type=lambda s: s.split(","), default=None)
    p.add_argument("--out", default="report", help="report folder (default: report)")
    p.add_argument("--quick", action="store_true", help="small data and few splits: a smoke run")
    p.add_argument("--splits", type=int, default=None, help="repeats per protocol (default 25)")
    p.add_argument(
        "--windows-s",
        type=lambda s: tuple(float(v) for v in s.split(",")),
        default=None,
        help="window lengths, comma separated (giguere2009 default 1,4; crunchbot2011: the "
        "accuracy sweep, default 0.01,0.02,0.05,0.1,0.2,0.5,1)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-progress", action="store_true")
    add_compute_options(p)
    p.set_defaults(func=cmd_reproduce)


class _Bars:
    """Progress bars for the library's ``progress(description, total)`` protocol."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.bar: tqdm | None = None

    def __call__(self, desc: str, total: int) -> Callable[[int], None]:
        self.close()
        if not self.enabled:
            return lambda n=1: None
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
    runners = {"giguere2009": _run_giguere2009, "crunchbot2011": _run_crunchbot2011}
    for paper in papers:
        out = args.out if len(papers) == 1 else f"{args.out}/{paper}"
        runners[paper](args, out, _Bars(enabled=not args.no_progress))
    return 0
