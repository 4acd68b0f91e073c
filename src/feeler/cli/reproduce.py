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


def _run_crunchbot2011(args: argparse.Namespace, out: str, bars: _Bars) -> None:
    from feeler.reproduce import crunchbot2011

    cfg_cls = crunchbot2011.Crunchbot2011Config
    changes: dict = {"seed": args.seed}
    if args.splits is not None:
        changes["n_splits"] = args.splits
    if args.windows_s is not None:
        changes["windows_s"] = args.windows_s
    cfg = cfg_cls.quick(**changes) if args.quick else cfg_cls(**changes)
    with backend(args), contextlib.closing(bars):
        res = crunchbot2011.run(out, config=cfg, progress=bars)
    print(
        f"crunchbot2011: report written to {out}/report.md and {out}/report.html "
        f"({res['seconds']:.0f} s)"
    )
    for model, d in res["distance"]["models"].items():
        se = d["std_error_mm"]
        per = ", ".join(f"{se[str(k + 1)]:.2f}" for k in range(res["distance"]["n_whiskers"]))
        print(f"  distance {model:<9} s.e. {per} mm; combined {se['combined']:.2f} mm")


def cmd_reproduce(args: argparse.Namespace) -> int:
    from feeler.reproduce import giguere2009

    papers = PAPERS if args.paper == "all" else (args.paper,)
    if args.paper == "crunchbot2011" and args.data is not None:
        raise ParameterError(
            "--data is not supported by crunchbot2011 (it runs on synthetic whiskers), "
            f"got --data {args.data}"
        )
    for paper in papers:
        out = args.out if len(papers) == 1 else f"{args.out}/{paper}"
        bars = _Bars(enabled=not args.no_progress)
        if paper == "crunchbot2011":
            _run_crunchbot2011(args, out, bars)
            continue
        cfg_cls = giguere2009.Giguere2009Config
        changes = {"seed": args.seed}
        if args.splits is not None:
            changes["n_splits"] = args.splits
        if args.windows_s is not None:
            changes["windows_s"] = args.windows_s
        cfg = cfg_cls.quick(**changes) if args.quick else cfg_cls(**changes)
        with backend(args), contextlib.closing(bars):
            res = giguere2009.run(
                out,
                data=args.data,
                data_format=args.format,
                channels=args.channels,
                config=cfg,
                progress=bars,
            )
        print(
            f"{paper}: report written to {out}/report.md and {out}/report.html "
            f"({res['seconds']:.0f} s)"
        )
        for key, d in res["table1"].items():
            print(
                f"  paper8 {key:<10} {100 * d['accuracy_mean']:5.1f} ± {100 * d['accuracy_std']:.1f} %"
            )
    return 0
