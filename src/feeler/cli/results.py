"""``feeler results``: rebuild every published record and the README blocks that show them."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from feeler._files import atomic_write
from feeler.cli.common import add_command, add_compute_options
from feeler.errors import ParameterError

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = add_command(
        sub,
        "results",
        "rebuild the records behind the README's numbers, then its result blocks",
        details="Runs the feeler command of every published record (docs/results/…json, each "
        "with its provenance: command, commit, code fingerprint, version, seed, machine, wall "
        "time), each in its own process, several at a time, then re-renders the README blocks "
        "between <!-- results:NAME --> markers from the records. A record is stale when a "
        "file of its code fingerprint has changed, its commit was dirty or it has none; "
        "--check fails on stale records and blocks, --stale lists them, --rerun-stale reruns "
        "only them. --benchmarks adds the benchmark records (benchmarks/results/, slow) to "
        "what is run; they are always listed and checked. Records that read a missing data "
        "folder (BorealTC beside the checkout, or $FEELER_BOREALTC) are skipped with a "
        "warning. The checkout is --root, else $FEELER_ROOT, else found from the working "
        "directory.",
        examples=["results", "results --only clustering --only table2 --jobs 2",
                  "results --list", "results --check", "results --stale",
                  "results --rerun-stale", "results --only bench/runtime --benchmarks",
                  "results --only distance --dask-local 2"],
    )
    p.add_argument("--only", action="append", default=None, metavar="NAME",
                   help="a record name (part of it) or a README block; repeatable")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--list", action="store_true", help="list the records and their commands")
    what.add_argument("--check", action="store_true",
                      help="run nothing; exit 1 when a README block differs from its records "
                      "or a record is stale")
    what.add_argument("--stale", action="store_true",
                      help="run nothing; list the stale records and why")
    what.add_argument("--rerun-stale", action="store_true", help="rerun only the stale records")
    p.add_argument("--benchmarks", action="store_true",
                   help="run the benchmark records too (slow: about 75 min; needs the bench extra)")
    p.add_argument("--root", default=None, metavar="DIR",
                   help="the checkout (default: $FEELER_ROOT, else found from the working "
                   "directory)")
    p.add_argument("--readme", default=None, help="the README whose blocks to render "
                   "(default: README.md in the root)")
    p.add_argument("--no-readme", action="store_true", help="do not touch the README")
    add_compute_options(p)
    p.set_defaults(func=cmd_results)


def _root(arg: str | None) -> Path:
    from feeler.experiments.checkout import ROOT_ENV, repository_root

    if arg is not None:
        root = Path(arg)
        if not root.is_dir():
            raise ParameterError(f"--root {arg}: expected the feeler checkout, found no folder")
        return root.resolve()
    root = repository_root()
    if root is None:
        raise ParameterError(f"{Path.cwd()}: not inside a feeler checkout; run from it, or "
                             f"give --root DIR or set {ROOT_ENV}")
    return root


def _wall_time(path: Path) -> float | None:
    """The ``wall_time_s`` a record's provenance holds, if any."""
    import json

    try:
        wall = json.loads(path.read_text(encoding="utf-8"))["provenance"]["wall_time_s"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return float(wall) if isinstance(wall, int | float) else None


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def cmd_results(args: argparse.Namespace) -> int:
    from feeler.reproduce.published import select
    from feeler.reproduce.readme import render_readme, stale_blocks
    from feeler.reproduce.rerun import stale_entries

    root = _root(args.root)
    listed = args.list or args.check or args.stale
    entries = select(args.only, benchmarks=args.benchmarks or listed)
    if args.only and not entries:
        raise ParameterError(f"--only {args.only}: no published record matches")
    if args.jobs is not None and args.jobs < 1:
        raise ParameterError(f"--jobs {args.jobs}: expected at least 1 process")
    readme = Path(args.readme) if args.readme is not None else root / "README.md"
    if args.list:
        for e in entries:
            last = _wall_time(root / e.path)
            print(f"{e.path}  [{e.block or 'no README block'}, ~{e.minutes:g} min"
                  f"{'' if last is None else f'; last run {last:.0f} s'}]\n    {e.shown}")
        return 0
    if args.check or args.stale or args.rerun_stale:
        stale = stale_entries(entries, root)
        if args.rerun_stale:
            entries = [e for e, _ in stale]
        else:
            for e, why in stale:
                if args.check:
                    _say(f"feeler: {e.path}: stale ({why}); rerun: feeler results --only "
                         f"{e.name}{' --benchmarks' if e.benchmark else ''}")
                else:
                    print(f"{e.path}  ({why})\n    {e.shown}")
            if args.stale:
                return 0
            blocks = stale_blocks(readme.read_text(), root)
            for name in blocks:
                _say(f"feeler: {readme}: block {name!r} differs from its records")
            return 1 if stale or blocks else 0
    return _run(args, entries, root, readme, render_readme)


def _run(args: argparse.Namespace, entries: list, root: Path, readme: Path,
         render_readme) -> int:
    from feeler.evaluation.parallel import compute_backend
    from feeler.reproduce.rerun import run_entries

    todo = []
    for e in entries:
        if e.needs is not None and not (root / e.needs).exists():
            _say(f"skip {e.path}: {e.needs} is missing")
        else:
            todo.append(e)
    dask = args.dask is not None or args.dask_local is not None
    jobs = args.jobs if args.jobs is not None else len(os.sched_getaffinity(0)) if hasattr(
        os, "sched_getaffinity") else (os.cpu_count() or 1)
    total = sum(e.minutes for e in todo)
    where = "on Dask" if dask else f"{jobs} at a time"
    _say(f"{len(todo)} records, about {total:.0f} min one after another on two cores; "
         f"running {where}")
    t0 = time.perf_counter()
    if dask:
        with compute_backend(dask=args.dask, dask_local=args.dask_local) as info:
            _say(f"Dask scheduler {info['address']}")
            outcomes = run_entries(todo, root, jobs=None, say=_say)
    else:
        outcomes = run_entries(todo, root, jobs=jobs, say=_say)
    _say(f"{len(outcomes)} records in {time.perf_counter() - t0:.0f} s")
    failed = [o.path for o in outcomes if o.returncode != 0]
    if not args.no_readme and readme.is_file():
        text = readme.read_text()
        new = render_readme(text, root)
        if new != text:
            with atomic_write(readme) as fh:
                fh.write(new)
            _say(f"rendered the result blocks of {readme}")
    if failed:
        print(f"feeler: error: {len(failed)} record(s) failed: {', '.join(failed)}",
              file=sys.stderr)
        return 2
    return 0
