"""Output files that are never half written: check first, write to a temporary name, rename.

Every command that writes checks its output paths before it computes anything
(:func:`check_output_file`, :func:`check_output_dir`) and writes through
:func:`atomic_write`, which writes a temporary file in the destination's folder and renames it
into place only when the write finished. An interrupted or failed write leaves the old file,
or nothing — never a truncated file.
"""

from __future__ import annotations

import contextlib
import functools
import json
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from types import MappingProxyType
from typing import IO, Any

from feeler.errors import FeelerError

__all__ = [
    "OutputError",
    "atomic_path",
    "atomic_write",
    "check_output_dir",
    "check_output_file",
    "json_default",
    "output_dir",
    "staged_dir",
    "write_json",
]


class OutputError(FeelerError, OSError):
    """An output path cannot be written: a missing or read-only folder, a directory in the way."""


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_output_file(path: str | os.PathLike[str]) -> Path:
    """Check that a file can be written at ``path`` (without creating anything).

    Raises
    ------
    OutputError
        ``path`` is a directory, or its nearest existing ancestor is not a writable folder.
    """
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"{p}: is a directory; expected a file name to write")
    if p.exists() and not os.access(p, os.W_OK):
        raise OutputError(f"{p}: the file exists and is not writable")
    anc = _nearest_existing(p.parent)
    if not anc.is_dir():
        raise OutputError(f"{p}: cannot create its folder, {anc} is a file")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: folder {anc} is not writable")
    return p


def check_output_dir(path: str | os.PathLike[str]) -> Path:
    """Check that ``path`` is, or can be created as, a writable folder (creates nothing)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{p}: a file stands where the output folder should be")
    anc = _nearest_existing(p)
    if not anc.is_dir():
        raise OutputError(f"{p}: cannot create the folder, {anc} is a file")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"{p}: folder {anc} is not writable")
    return p


@functools.cache
def _umask() -> int:
    """The process's umask, read once (``os.umask`` can only be read by setting it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _make_parents(folder: Path) -> list[Path]:
    """``mkdir -p folder``; returns the folders it created, deepest first."""
    created = []
    p = folder
    while not p.exists() and p != p.parent:
        created.append(p)
        p = p.parent
    folder.mkdir(parents=True, exist_ok=True)
    return created


def _remove_empty(created: list[Path]) -> None:
    """Remove the folders :func:`_make_parents` created, deepest first, while they are empty."""
    for d in created:
        try:
            d.rmdir()
        except OSError:
            return


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer that takes a file name; renamed onto
    ``path`` when the block succeeds.

    The temporary name ends with ``path``'s suffix (``.npz``, ``.png``, ``.skops``), so writers
    that choose a format by suffix, or append one, write the same file. Parents are created
    (and removed again if the block fails and they stayed empty). On any exception
    (KeyboardInterrupt included) the temporary file is removed and ``path`` keeps its old
    content, or stays absent.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    p = check_output_file(path)
    created = _make_parents(p.parent)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.stem}.", suffix=f".part{p.suffix}", dir=p.parent)
        os.close(fd)
        try:
            yield Path(tmp)
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, p)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
    except BaseException:
        _remove_empty(created)
        raise


@contextlib.contextmanager
def atomic_write(
    path: str | os.PathLike[str], mode: str = "w", **open_kwargs: Any
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; rename it onto ``path`` when the block succeeds.

    Parents are created. On any exception (KeyboardInterrupt included) the temporary file is
    removed and ``path`` keeps its old content, or stays absent.
    """
    if "w" not in mode:
        raise ValueError(f"atomic_write needs a write mode, got {mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **open_kwargs) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())


@contextlib.contextmanager
def staged_dir(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary folder beside ``path`` to write a folder of files into; moved into place
    when the block succeeds.

    If ``path`` does not exist the temporary folder is renamed to it; otherwise every file is
    renamed into ``path`` (replacing files of the same name, keeping the others). On any
    exception the temporary folder is removed: ``path`` holds its old files, or does not exist.
    """
    p = check_output_dir(path)
    created = _make_parents(p.parent)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent))
        try:
            yield tmp
            if not p.exists():
                os.chmod(tmp, 0o777 & ~_umask())
                os.replace(tmp, p)
            else:
                for f in sorted(tmp.rglob("*")):
                    if f.is_file():
                        dest = p / f.relative_to(tmp)
                        dest.parent.mkdir(parents=True, exist_ok=True)
                        os.replace(f, dest)
                shutil.rmtree(tmp)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    except BaseException:
        _remove_empty(created)
        raise


@contextlib.contextmanager
def output_dir(path: str | os.PathLike[str], *, keep_partial: bool = False) -> Iterator[Path]:
    """Create the output folder ``path`` (and its parents) for a block that writes into it.

    If the block fails (KeyboardInterrupt included), the folders this call created are
    removed again: with their partial content, or — ``keep_partial=True`` — only while empty.
    A folder that existed before is left as it is.
    """
    p = check_output_dir(path)
    created = _make_parents(p)
    try:
        yield p
    except BaseException:
        if created and not keep_partial:
            shutil.rmtree(created[0], ignore_errors=True)
            _remove_empty(created[1:])
        else:
            _remove_empty(created)
        raise


def json_default(o: Any) -> Any:
    """``json.dumps(default=...)`` for numpy scalars and arrays and paths."""
    np = sys.modules.get("numpy")  # a numpy value means numpy is imported; not imported here
    if np is not None and isinstance(o, np.generic):
        return o.item()
    if np is not None and isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, os.PathLike):
        return os.fspath(o)
    if isinstance(o, MappingProxyType):
        return dict(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_json(obj: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``obj`` as indented JSON to ``path``, atomically."""
    text = json.dumps(obj, indent=2, default=json_default) + "\n"
    with atomic_write(path) as fh:
        fh.write(text)
    return Path(path)
