"""Options and helpers shared by the subcommands: data loading, progress bars, JSON output.

Light to import (the standard library and feeler's own small modules): every command's
``--help`` imports it. What loading data, progress bars and compute backends need is imported
where they are used.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import re
import sys
import textwrap
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any

from feeler._files import json_default, write_json
from feeler._validation import check_int, check_real
from feeler.errors import DataError

if TYPE_CHECKING:
    from feeler.signals import Dataset, Recording

FORMATS = ("auto", "folder", "borealtc")


def add_command(
    sub: argparse._SubParsersAction,
    name: str,
    summary: str,
    *,
    examples: Sequence[str],
    details: str | None = None,
    outputs: str | None = None,
) -> argparse.ArgumentParser:
    """A subcommand whose ``--help`` has its one-line ``summary``, ``details``, what it
    writes (``outputs``) and ``examples`` (one command line each, without ``feeler``)."""
    description = summary if details is None else f"{summary}\n\n{textwrap.fill(details, 78)}"
    epilog = ""
    if outputs:
        epilog += f"output:\n{outputs}\n\n"
    epilog += "example" + ("s" if len(examples) > 1 else "") + ":\n"
    epilog += "\n".join(f"  feeler {e}" for e in examples)
    return sub.add_parser(name, help=summary, description=description, epilog=epilog)


def add_format_options(p: argparse.ArgumentParser) -> None:
    """``--format``, ``--channels``, ``--rate-hz``, ``--topic`` and ``--resample-hz`` of a
    dataset reader."""
    p.add_argument("--format", default="auto", choices=FORMATS,
                   help="dataset layout; auto recognises BorealTC by its imu_XX.csv files")
    p.add_argument(
        "--channels", type=_csv_list, default=None,
        help="channels to use, comma separated (default: all of the recording's)",
    )
    p.add_argument(
        "--rate-hz", type=float, default=None,
        help="rate of CSV files without a time column (default: read from the file)",
    )
    add_bag_options(p)


def add_bag_options(p: argparse.ArgumentParser, *, labels: bool = True) -> None:
    """``--topic`` (repeatable), ``--labels-topic`` (unless ``labels`` is false) and
    ``--resample-hz`` of ROS bag and MCAP input."""
    p.add_argument(
        "--topic", dest="topics", action="append", default=None, metavar="TOPIC",
        help="ROS bag / MCAP topic to read, one channel group each (repeat for several; "
        "default: the bag's one topic of a supported type); SOURCE:=NAME reads SOURCE under "
        "the name NAME, as ROS remaps (--topic /imu/data:=/imu)",
    )
    if not labels:
        p.set_defaults(labels_topic=None)
    else:
        p.add_argument(
            "--labels-topic", default=None, metavar="TOPIC",
            help="a std_msgs/msg/String topic of each ROS bag that labels it: each message "
            "names the terrain from its stamp until the next (wins over folder names and "
            "sidecars)",
        )
    p.add_argument(
        "--resample-hz", type=float, default=None, metavar="HZ",
        help="resample ROS bag topics onto an even clock at HZ (needed for uneven stamps)",
    )


DATA_HELP = ("dataset folder (<label>/<run>.wav|csv|npz|bag, or BorealTC) or one recording "
             "(a file, or a ROS 2 bag folder)")


def add_data_options(
    p: argparse.ArgumentParser, *, window: bool = True, data_help: str = DATA_HELP
) -> None:
    """``--data``, ``--format``, ``--channels``, ``--rate-hz`` and the window options."""
    p.add_argument("--data", required=True, help=data_help)
    add_format_options(p)
    if window:
        p.add_argument("--window-s", type=float, required=True, help="window length in seconds")
        p.add_argument(
            "--hop-s", type=float, default=None,
            help="time between window starts, s (default: the window length, no overlap)",
        )
        p.add_argument(
            "--straddle",
            default="drop",
            choices=["drop", "majority"],
            help="windows covering two labels: drop them or take the majority label",
        )


def check_window_options(args: argparse.Namespace) -> None:
    """``window_s`` and ``hop_s`` are > 0 (named as the library names them)."""
    if getattr(args, "window_s", None) is not None:
        check_real("window_s", args.window_s, low=0, low_open=True)
    if getattr(args, "hop_s", None) is not None:
        check_real("hop_s", args.hop_s, low=0, low_open=True)


def check_jobs(args: argparse.Namespace) -> None:
    """``--jobs`` and ``--dask-local`` are >= 1 when given."""
    if getattr(args, "jobs", None) is not None:
        check_int("jobs", args.jobs, low=1)
    if getattr(args, "dask_local", None) is not None:
        check_int("dask_local", args.dask_local, low=1)


def require_classes(ds: Dataset, command: str, *, classes: Sequence[str] | None = None) -> None:
    """Refuse a dataset with fewer than two classes: nothing to tell apart."""
    have = list(ds.classes if classes is None else classes)
    if len(have) < 2:
        found = f"only the class {have[0]!r}" if have else "no labelled recording"
        raise DataError(
            f"{ds.root}: {command} needs at least two classes (one sub-folder per terrain, or "
            f"label sidecars), found {found}"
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
    """The dataset of ``--data`` with ``--format``, ``--channels``, ``--rate-hz``, ``--topic``,
    ``--labels-topic`` and ``--resample-hz``."""
    from feeler.signals import load_dataset

    return load_dataset(
        args.data, format=args.format, channels=args.channels, rate_hz=args.rate_hz,
        topics=args.topics, resample_hz=args.resample_hz, labels_topic=args.labels_topic,
    )


def match_model(rec: Recording, tm: Any, where: Any, model_name: Any, *,
                channels: Sequence[str] | None = None) -> Recording:
    """``rec`` with the model's channels (``--channels`` first, when given), or a DataError
    that lists both sides and suggests a remap (``--topic SOURCE:=NAME``) or ``--channels``."""
    import numpy as np

    from feeler.signals.rosbag import suggest_remap

    if not np.isclose(rec.rate_hz, tm.rate_hz, rtol=1e-6):
        raise DataError(f"{where}: rate {rec.rate_hz:g} Hz, the model expects {tm.rate_hz:g} Hz")
    if channels is not None:
        rec = rec.select(channels)
    if rec.channels == tm.channels:
        return rec
    unnamed = all(re.fullmatch(r"ch\d+", c) for c in rec.channels)
    if unnamed and rec.n_channels == len(tm.channels):
        return rec.replace(channels=tm.channels)  # unnamed WAV channels, in the model's order
    hint = ""
    remaps = suggest_remap(rec.channels, tm.channels)
    if set(tm.channels) <= set(rec.channels):
        hint = f"; choose them with --channels {','.join(tm.channels)}"
    elif remaps:
        hint = "; read the recording's topic under the model's name with " + " ".join(
            f"--topic {r}" for r in remaps)
    raise DataError(
        f"{where}: {rec.n_channels} channel(s) {', '.join(rec.channels)}; the model "
        f"{model_name} was trained on {len(tm.channels)} channel(s) "
        f"{', '.join(tm.channels)}{hint}"
    )


@contextlib.contextmanager
def backend(args: argparse.Namespace) -> Iterator[dict[str, Any]]:
    from feeler.evaluation import compute_backend

    with compute_backend(dask=args.dask, dask_local=args.dask_local, n_jobs=args.jobs) as info:
        yield info


@contextlib.contextmanager
def progress(total: int, desc: str, *, enabled: bool = True) -> Iterator[Any]:
    """A tqdm bar on stderr; yields its ``update`` method (or a no-op)."""
    if not enabled:
        yield lambda n=1: None
        return
    from tqdm import tqdm

    with tqdm(total=total, desc=desc, file=sys.stderr, leave=False, dynamic_ncols=True) as bar:
        yield bar.update


def dump_json(obj: Any, path: str | None) -> None:
    """Write ``obj`` as JSON to ``path`` ('-' for stdout), atomically.

    A dict gets a ``provenance`` entry (command, commit, version, seed, machine) unless it has
    one; the seed is its ``seed`` entry when it has one.
    """
    if path is None:
        return
    if isinstance(obj, dict):
        from feeler.experiments.record import with_provenance

        seed = obj.get("seed")
        obj = with_provenance(obj, seed if isinstance(seed, int) else None)
    if path == "-":
        print(json.dumps(obj, indent=2, default=json_default))
    else:
        write_json(obj, path)
