"""``feeler reproduce giguere2009 | all``."""

from __future__ import annotations

import argparse
import contextlib
import sys
from collections.abc import Callable

from tqdm import tqdm

from feeler.cli.common import add_compute_options, backend

PAPERS = ("giguere2009",)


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
        help="window lengths, comma separated (default 1,4)",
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


def cmd_reproduce(args: argparse.Namespace) -> int:
    from feeler.reproduce import giguere2009

    papers = PAPERS if args.paper == "all" else (args.paper,)
    for paper in papers:
        cfg_cls = giguere2009.Giguere2009Config
        changes = {"seed": args.seed}
        if args.splits is not None:
            changes["n_splits"] = args.splits
        if args.windows_s is not None:
            changes["windows_s"] = args.windows_s
        cfg = cfg_cls.quick(**changes) if args.quick else cfg_cls(**changes)
        out = args.out if len(papers) == 1 else f"{args.out}/{paper}"
        bars = _Bars(enabled=not args.no_progress)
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
