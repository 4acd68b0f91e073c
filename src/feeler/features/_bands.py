"""Log-spaced frequency bands, shared by the ``multiband`` and ``multiscale`` features."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["cached_log_edges", "log_bands", "log_edges"]

_EPS = 1e-12


def log_edges(n_bins: int, n_bands: int) -> np.ndarray:
    """Bin edges of ``n_bands`` log-spaced bands over bins 1 .. n_bins (DC left out).

    Every band gets at least one bin; when there are fewer bins than bands the last edges
    repeat ``n_bins`` (empty bands, see :func:`log_bands`).

    >>> log_edges(257, 4).tolist()
    [1, 4, 16, 64, 257]
    """
    e = np.round(np.geomspace(1, n_bins, n_bands + 1)).astype(int)
    for i in range(1, len(e)):  # at least one bin per band
        e[i] = max(e[i], e[i - 1] + 1)
    return np.minimum(e, n_bins)


@lru_cache(maxsize=64)
def cached_log_edges(n_bins: int, n_bands: int) -> np.ndarray:
    """:func:`log_edges` as a read-only int64 array, computed once per ``(n_bins, n_bands)``
    (for the compiled feature passes, called on every window live)."""
    e = np.ascontiguousarray(log_edges(n_bins, n_bands), dtype=np.int64)
    e.setflags(write=False)
    return e


def log_bands(P: np.ndarray, n_bands: int) -> np.ndarray:
    """Natural log of the mean of ``P`` (power, bins last, DC first) in each log-spaced band.

    Parameters
    ----------
    P : ndarray, shape (..., n_bins)
    n_bands : int

    Returns
    -------
    ndarray, shape (..., n_bands)
        ``log(mean(P[..., lo:hi]) + 1e-12)`` per band of :func:`log_edges`; an empty band
        (more bands than bins) repeats the band below it.
    """
    e = log_edges(P.shape[-1], n_bands)
    out = np.empty((*P.shape[:-1], n_bands))
    for b in range(n_bands):
        lo, hi = e[b], e[b + 1]
        if lo >= hi:
            out[..., b] = out[..., b - 1] if b else np.log(_EPS)
        else:
            out[..., b] = np.log(P[..., lo:hi].mean(axis=-1) + _EPS)
    return out
