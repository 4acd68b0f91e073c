"""Options and helpers shared by the subcommands: data loading, progress bars, JSON output."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from feeler.evaluation import compute_backend
from feeler.signals import Dataset, load_dataset


def add_data_options(p: argparse.ArgumentParser, *, window: bool = True) -> None:
    """``--data``, ``--format``, ``--channels``, ``--rate-hz`` and the window options."""
    p.add_argument("--data", required=True, help="dataset folder or recording file")
    p.add_argument("--format", default="auto", choices=["auto", "folder", "borealtc"])
    p.add_argument(
        "--channels", type=_csv_list, default=None, help="channels to use, comma separated"
    )
    p.add_argument(
        "--rate-hz", type=float, default=None, help="rate of CSV files without a time column"
    )
    if window:
        p.add_argument("--window-s", type=float, required=True, help="window length in seconds")
        p.add_argument(
            "--hop-s", type=float, default=None, help="hop between windows (default: no overlap)"
        )
        p.add_argument(
            "--straddle",
            default="drop",
            choices=["drop", "majority"],
            help="windows covering two labels: drop them or take the majority label",
        )


def add_compute_options(p: argparse.ArgumentParser) -> None:
    """``--jobs``, ``--dask`` and ``--dask-local``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--dask", metavar="ADDRESS", default=None, help="run on a Dask scheduler")
    g.add_argument(
        "--dask-local",
        metavar="N",
        type=int,
        default=None,
        help="start a local Dask cluster of N workers on 127.0.0.1",
    )
    p.add_argument(
        "--jobs", type=int, default=None, help="local parallel jobs (default: all cores)"
    )


def _csv_list(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def load(args: argparse.Namespace) -> Dataset:
    return load_dataset(args.data, format=args.format, channels=args.channels, rate_hz=args.rate_hz)


@contextlib.contextmanager
def backend(args: argparse.Namespace) -> Iterator[dict[str, Any]]:
    with compute_backend(dask=args.dask, dask_local=args.dask_local, n_jobs=args.jobs) as info:
        yield info


@contextlib.contextmanager
def progress(total: int, desc: str, *, enabled: bool = True) -> Iterator[Any]:
    """A tqdm bar on stderr; yields its ``update`` method (or a no-op)."""
    if not enabled:
        yield lambda n=1: None
        return
    with tqdm(total=total, desc=desc, file=sys.stderr, leave=False, dynamic_ncols=True) as bar:
        yield bar.update


def _default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def dump_json(obj: Any, path: str | None) -> None:
    """Write ``obj`` as JSON to ``path`` ('-' for stdout)."""
    if path is None:
        return
    text = json.dumps(obj, indent=2, default=_default)
    if path == "-":
        print(text)
    else:
        Path(path).write_text(text + "\n")
