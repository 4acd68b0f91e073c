"""Result records and their provenance: what every experiment returns.

An experiment is a pure function of a frozen config dataclass. It returns an
:class:`ExperimentRecord` — the config, the numbers, the data its figures are drawn from, and
the :class:`Provenance` that says how to rebuild it (command, commit, code fingerprint, version,
seed, machine, wall time), the way asv stores a benchmark result with its commit and
environment; :mod:`feeler.experiments.checkout` says what the fingerprint holds and when a
record is stale. Records never print,
plot or write; :mod:`feeler.reproduce` and :mod:`feeler.cli` do that.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import datetime as _dt
import math
import os
import platform as _platform
import shlex
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from feeler import __version__
from feeler.experiments.checkout import code_fingerprint, git_commit

__all__ = [
    "ExperimentRecord",
    "Provenance",
    "command_line",
    "cpu_model",
    "git_commit",
    "jsonable",
    "provenance",
    "with_provenance",
]

#: The command line being run (set by ``feeler`` for every command it dispatches).
_COMMAND: contextvars.ContextVar[str | None] = contextvars.ContextVar("command", default=None)

#: When the running command started (``time.perf_counter``), for the records' wall time.
_STARTED: contextvars.ContextVar[float | None] = contextvars.ContextVar("started", default=None)


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo``, else :func:`platform.processor`."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return _platform.processor() or "unknown"


@contextlib.contextmanager
def command_line(command: str):
    """Within the block, records made without an explicit command name ``command``, and
    their wall time counts from the block's start."""
    token = _COMMAND.set(command)
    started = _STARTED.set(time.perf_counter())
    try:
        yield
    finally:
        _STARTED.reset(started)
        _COMMAND.reset(token)


def _default_command() -> str:
    if _COMMAND.get() is not None:
        return _COMMAND.get()
    argv = list(sys.argv)
    if argv and Path(argv[0]).name in {"feeler", "__main__.py"}:
        argv[0] = "feeler"
    return shlex.join(argv) if argv else ""


@dataclass(frozen=True)
class Provenance:
    """How a record was made.

    Attributes
    ----------
    command : str
        The command line that produced it (``feeler cluster --data … --json …``).
    git_commit : str or None
        Commit of the checkout found from the working directory (``-dirty`` with uncommitted
        changes; ``None`` outside a git checkout).
    feeler_version, python, platform : str
    created_utc : str
        ISO 8601 time, UTC, seconds.
    seed : int or None
        The root seed of the experiment.
    cpu : str
        The CPU's model name.
    code : mapping of str to str
        SHA-256 of every imported ``feeler`` file, by path in the repository
        (:func:`feeler.experiments.checkout.code_fingerprint`).
    wall_time_s : float or None
        Seconds from the start of the ``feeler`` command to the record (``None`` when made
        outside a command).
    """

    command: str
    git_commit: str | None
    feeler_version: str
    created_utc: str
    seed: int | None
    python: str
    platform: str
    cpu: str = ""
    code: Mapping[str, str] = field(default_factory=dict)
    wall_time_s: float | None = None

    def to_dict(self) -> dict[str, Any]:
        out = dataclasses.asdict(self)
        out["code"] = dict(self.code)
        return out


def provenance(seed: int | None, *, command: str | None = None,
               extra_code: tuple[str | os.PathLike[str], ...] = ()) -> Provenance:
    """The provenance of a record made now from this checkout.

    ``command`` defaults to the running process's command line; ``extra_code`` are files
    fingerprinted beside the imported ``feeler`` modules (a benchmark's script).
    """
    started = _STARTED.get()
    return Provenance(
        command=_default_command() if command is None else command,
        git_commit=git_commit(),
        feeler_version=__version__,
        created_utc=_dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        seed=None if seed is None else int(seed),
        python=_platform.python_version(),
        platform=_platform.platform(),
        cpu=cpu_model(),
        code=code_fingerprint(extra_code),
        wall_time_s=None if started is None else round(time.perf_counter() - started, 1),
    )


def with_provenance(doc: Mapping[str, Any], seed: int | None = None) -> dict[str, Any]:
    """``doc`` with a ``provenance`` entry (kept if it has one already)."""
    out = dict(doc)
    if "provenance" not in out:
        out["provenance"] = provenance(seed).to_dict()
    return out


def jsonable(obj: Any) -> Any:
    """``obj`` as plain JSON types: dicts with str keys, lists, floats, ints, str, None.

    Dataclasses become dicts, numpy arrays lists, tuples lists, non-finite floats ``None``
    (JSON has no NaN), paths strings.
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, bool | int | str) or obj is None:
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


@dataclass(frozen=True)
class ExperimentRecord:
    """What one experiment returns (like scipy's ``OptimizeResult``: named fields, no behaviour).

    Attributes
    ----------
    experiment : str
        Registered name of the experiment (``"table1"``, ``"clustering"``, …).
    config : dataclass
        The frozen config it ran with.
    numbers : mapping
        The published figures, JSON-ready. ``accuracy`` values are fractions in [0, 1].
    figures : mapping
        The data the figures are drawn from (arrays allowed); not part of the JSON unless
        asked for.
    provenance : Provenance
    description : str
        One paragraph: what the numbers are and how to read them.
    """

    experiment: str
    config: Any
    numbers: Mapping[str, Any]
    provenance: Provenance
    figures: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "numbers", MappingProxyType(dict(self.numbers)))
        object.__setattr__(self, "figures", MappingProxyType(dict(self.figures)))

    def to_dict(self, *, figures: bool = False) -> dict[str, Any]:
        """The JSON form: ``experiment``, ``description``, every number at the top level,
        then ``config`` and ``provenance`` (and ``figures`` when asked)."""
        clash = {"experiment", "description", "config", "provenance", "figures"} & set(
            self.numbers)
        if clash:
            raise ValueError(f"numbers may not use the reserved keys {sorted(clash)}")
        out = {
            "experiment": self.experiment,
            "description": self.description,
            **jsonable(self.numbers),
            "config": jsonable(self.config),
            "provenance": self.provenance.to_dict(),
        }
        if figures:
            out["figures"] = jsonable(self.figures)
        return out
