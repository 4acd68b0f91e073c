"""One way to compile a kernel with numba, shared by every package that has one."""

from __future__ import annotations

import logging

from numba import njit

__all__ = ["compiled"]

logger = logging.getLogger(__name__)


def compiled(fn=None, *, fastmath=False, error_model="python"):
    """``njit(nogil=True)`` with the machine code cached on disk, or compiled once per process
    where nothing is writable (numba then finds no cache location and refuses ``cache=True``:
    a read-only install and home directory). Use as ``@compiled`` or
    ``@compiled(fastmath=..., error_model=...)`` (``"numpy"``: 0/0 is nan)."""
    if fn is None:
        return lambda f: compiled(f, fastmath=fastmath, error_model=error_model)
    opts = {"nogil": True, "fastmath": fastmath, "error_model": error_model}
    try:
        return njit(cache=True, **opts)(fn)
    except RuntimeError as exc:  # pragma: no cover - read-only install
        logger.info("numba cannot cache %s (%s); compiling it once per process", fn.__name__, exc)
        return njit(cache=False, **opts)(fn)
