"""The checkout a record is made from: its root, its commit and the fingerprint of its code.

A record's provenance names the commit it was made at and, in ``code``, the SHA-256 of every
file of the ``feeler`` package the process had imported when the record was made (paths
relative to the repository, ``src/feeler/features/multiband.py``). The rule: *a module is in
the fingerprint when it is in* ``sys.modules`` *of the process that makes the record*. Each
``feeler`` command runs in a fresh process under ``feeler results``, so the same command on
the same code imports the same modules and gets the same map; anyone can recompute a hash
with ``sha256sum``. A record is *stale* (:func:`staleness`) when a file of its map no longer
hashes the same in the checkout, when its commit was dirty, or when it has no map at all. A
module an experiment would newly import can only be reached through a module it imported
before, whose change already marks the record stale. Work sent to joblib workers runs
functions of modules the parent imported to send them; a module imported only inside a
worker process is not listed.

The root of the checkout is ``$FEELER_ROOT`` when set, else the nearest folder at or above
the working directory holding ``pyproject.toml`` and ``src/feeler/`` (:func:`repository_root`);
nothing here looks at where the installed package sits.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from feeler.errors import ParameterError

__all__ = ["ROOT_ENV", "code_fingerprint", "file_sha256", "git_commit", "repository_root",
           "staleness"]

#: The environment variable that names the checkout's root.
ROOT_ENV = "FEELER_ROOT"


def _is_checkout(d: Path) -> bool:
    return (d / "pyproject.toml").is_file() and (d / "src" / "feeler" / "__init__.py").is_file()


def repository_root(start: str | os.PathLike[str] | None = None) -> Path | None:
    """The feeler checkout to work in: ``$FEELER_ROOT``, else found from ``start`` (the
    working directory by default) upwards; ``None`` outside a checkout.

    Raises
    ------
    ParameterError
        When ``$FEELER_ROOT`` is set to a folder that is not a feeler checkout.
    """
    env = os.environ.get(ROOT_ENV)
    if env:
        p = Path(env).expanduser().resolve()
        if not _is_checkout(p):
            raise ParameterError(f"{ROOT_ENV}={env}: expected a feeler checkout (a folder with "
                                 "pyproject.toml and src/feeler/), found none there")
        return p
    here = Path.cwd() if start is None else Path(start)
    here = here.resolve()
    for d in (here, *here.parents):
        if _is_checkout(d):
            return d
    return None


def git_commit(root: str | os.PathLike[str] | None = None) -> str | None:
    """The commit of the checkout: ``<sha>``, ``<sha>-dirty`` or ``None``.

    ``root`` defaults to :func:`repository_root`. ``-dirty`` marks a work tree with
    uncommitted changes to tracked files other than the records in ``docs/results/`` (which
    ``feeler results`` rewrites as it goes) and ``benchmarks/results/`` (which the benchmarks
    rewrite). ``None`` outside a git checkout (an installed wheel run elsewhere) or without git.
    """
    where = Path(root) if root is not None else repository_root()
    if where is None:
        return None
    try:
        sha = subprocess.run(
            ["git", "-C", str(where), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(where), "status", "--porcelain", "--untracked-files=no", "--",
             ".", ":(exclude)docs/results", ":(exclude)benchmarks/results"],
            capture_output=True, text=True, timeout=10, check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    if not sha:
        return None
    return f"{sha}-dirty" if dirty else sha


def file_sha256(path: str | os.PathLike[str]) -> str | None:
    """The SHA-256 of a file's bytes, hex; ``None`` when it does not exist."""
    try:
        with open(path, "rb") as fh:
            return hashlib.file_digest(fh, "sha256").hexdigest()
    except FileNotFoundError:
        return None


def _package_dir() -> Path:
    import feeler

    return Path(feeler.__file__).resolve().parent


def code_fingerprint(extra: Iterable[str | os.PathLike[str]] = (),
                     root: str | os.PathLike[str] | None = None) -> dict[str, str]:
    """``{path: sha256}`` of every imported ``feeler`` module, sorted by path.

    Package files are keyed ``src/feeler/…`` (the repository's layout, wherever the package
    is installed). ``extra`` files (a benchmark script) are keyed relative to ``root``
    (default :func:`repository_root`), or by their absolute path outside it.
    """
    pkg = _package_dir()
    files: dict[str, Path] = {}
    for name, mod in list(sys.modules.items()):
        if name != "feeler" and not name.startswith("feeler."):
            continue
        f = getattr(mod, "__file__", None)
        if not f:
            continue
        p = Path(f).resolve()
        try:
            files["src/feeler/" + p.relative_to(pkg).as_posix()] = p
        except ValueError:
            continue
    base = Path(root) if root is not None else repository_root()
    for e in extra:
        p = Path(e).resolve()
        try:
            key = p.relative_to(base.resolve()).as_posix() if base is not None else str(p)
        except ValueError:
            key = str(p)
        files[key] = p
    out = {}
    for key in sorted(files):
        h = file_sha256(files[key])
        if h is not None:
            out[key] = h
    return out


def staleness(provenance: Mapping[str, Any] | None, root: str | os.PathLike[str]) -> str | None:
    """Why a record with this ``provenance`` does not hold for the checkout at ``root``
    (``None`` when it does): no provenance, no commit, a dirty commit, no ``code``
    fingerprint, or files whose hash differs (or that are gone)."""
    if not isinstance(provenance, Mapping):
        return "no provenance"
    commit = provenance.get("git_commit")
    if not commit or commit == "unknown":
        return "no commit"
    if str(commit).endswith("-dirty"):
        return f"made from a tree with uncommitted changes ({commit})"
    code = provenance.get("code")
    if not isinstance(code, Mapping) or not code:
        return "no code fingerprint"
    root = Path(root)
    changed = [p for p, h in code.items() if file_sha256(root / p) != h]
    if changed:
        shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3
                                          else "")
        return f"{len(changed)} file(s) changed since: {shown}"
    return None
