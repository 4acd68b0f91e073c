"""Run published records' commands, each in a fresh process, on local cores or a Dask cluster.

Every entry of :mod:`feeler.reproduce.published` is run as its own process from the
checkout's root (``python -m feeler …`` or ``python benchmarks/….py``), so its record's code
fingerprint lists what that command imports and nothing a neighbour did
(:mod:`feeler.experiments.checkout`). No record reads another's, so they run in any order:
:func:`run_entries` starts the longest first (by ``minutes``) on ``jobs`` local slots
(joblib threads, each waiting on its process) or on the workers of a Dask cluster, and
reports each one as it ends. :func:`stale_entries` names the records that no
longer hold for the checkout.
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from feeler.experiments.checkout import staleness
from feeler.reproduce.published import Published

__all__ = ["Outcome", "run_entries", "run_entry", "stale_entries"]

logger = logging.getLogger(__name__)

#: How many characters of a failed command's stderr are kept.
_TAIL = 2000


@dataclass(frozen=True)
class Outcome:
    """How one entry's run went.

    Attributes
    ----------
    path : str
        The record it writes.
    returncode : int
        The process's exit status (``-N``: killed by signal N).
    seconds : float
        Its wall time.
    stderr_tail : str
        The end of its stderr (empty on success).
    """

    path: str
    returncode: int
    seconds: float
    stderr_tail: str = ""


def run_entry(entry: Published, root: str, python: str | None = None) -> Outcome:
    """Run ``entry``'s command in a fresh process with ``root`` as working directory."""
    t0 = time.perf_counter()
    proc = subprocess.run(entry.command(python or sys.executable), cwd=root,
                          capture_output=True, text=True, check=False)
    tail = "" if proc.returncode == 0 else proc.stderr[-_TAIL:]
    return Outcome(entry.path, proc.returncode, round(time.perf_counter() - t0, 1), tail)


def run_entries(entries: Sequence[Published], root: str | os.PathLike[str], *,
                jobs: int | None = 1, say: Callable[[str], None] | None = None) -> list[Outcome]:
    """Run every entry (longest first) and return their outcomes in the order they ended.

    ``jobs`` processes at a time on this machine (joblib threads, each waiting on its
    process); ``jobs=None`` hands them to the joblib backend in force instead — Dask within
    :func:`feeler.evaluation.parallel.compute_backend` (its workers must see ``root`` at the
    same path: a local cluster, or a shared file system). ``say`` gets one progress line per
    start (local runs) and per end.
    """
    from joblib import Parallel, delayed

    say = say or (lambda line: None)
    root = str(Path(root).resolve())
    order = sorted(entries, key=lambda e: -e.minutes)

    def one(e: Published) -> Outcome:
        say(f"start {e.name}: {e.shown}")
        return run_entry(e, root)

    if jobs is None:
        runs = Parallel(n_jobs=-1, return_as="generator_unordered")(
            delayed(run_entry)(e, root) for e in order)
    else:
        runs = Parallel(n_jobs=jobs, backend="threading", return_as="generator_unordered")(
            delayed(one)(e) for e in order)
    t0, out = time.perf_counter(), []
    for o in runs:
        out.append(o)
        say(f"[{len(out)}/{len(order)}] {'done' if o.returncode == 0 else 'FAILED'} {o.path} "
            f"in {o.seconds:.0f} s (exit {o.returncode}; {time.perf_counter() - t0:.0f} s "
            "elapsed)")
        if o.returncode != 0 and o.stderr_tail:
            say("    " + o.stderr_tail.strip().replace("\n", "\n    "))
    return out


def stale_entries(entries: Sequence[Published],
                  root: str | os.PathLike[str]) -> list[tuple[Published, str]]:
    """``(entry, reason)`` for every entry whose record is missing or stale at ``root``.

    An entry that reads a data folder absent at ``root`` and has no record is left out.
    """
    root = Path(root)
    out = []
    for e in entries:
        p = root / e.path
        if not p.is_file():
            if e.needs is None or (root / e.needs).exists():
                out.append((e, "no record"))
            continue
        try:
            doc = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            out.append((e, f"unreadable record ({exc})"))
            continue
        why = staleness(doc.get("provenance") if isinstance(doc, dict) else None, root)
        if why is not None:
            out.append((e, why))
    return out
