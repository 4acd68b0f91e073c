"""The paper-8 features in two compiled sweeps per window (numba), for long windows.

:mod:`feeler.features.paper8` states each feature as a short numpy expression; that is the
reference. Each numpy expression is a pass over the samples, and the eight features take about
twenty of them, so on 4000-sample windows the arithmetic waits on memory. Here one compiled
loop per window gathers the sum, the total variation and the threshold crossings, a second one
the four central moments, and a third sums the upper half of the amplitude spectrum from numpy's
``rfft`` (numba has no FFT). The loops run over windows in compiled code, never in Python.

Sums are accumulated in float64 with reassociation allowed (so the compiler may use SIMD
lanes); they agree with the numpy reference to rounding, about ``1e-13`` relative. ``nan`` and
``inf`` keep their IEEE meaning (no ``nnan``/``ninf`` fast-math flags).
"""

from __future__ import annotations

import numpy as np

from feeler._numba import compiled
from feeler.errors import DataError
from feeler.features import paper8

__all__ = ["paper8_features"]

_FLAGS = {"reassoc", "contract", "nsz"}



_compiled = compiled(fastmath=_FLAGS)


@_compiled
def _time_domain(x, low, inv, n_levels, out):  # pragma: no cover - compiled
    n, n_ch, w = x.shape
    top = float(n_levels)
    for i in range(n):
        for c in range(n_ch):
            row = x[i, c]
            iv = inv[c]
            off = 1.0 - low[c] * iv
            s = row[0]
            tv = 0.0
            cross = 0
            k_prev = int(min(max(row[0] * iv + off, 0.0), top))
            for t in range(1, w):
                a = row[t]
                s += a
                tv += abs(a - row[t - 1])
                k = int(min(max(a * iv + off, 0.0), top))
                cross += abs(k - k_prev)
                k_prev = k
            mu = s / w
            m2 = 0.0
            m3 = 0.0
            m4 = 0.0
            m5 = 0.0
            for t in range(w):
                d = row[t] - mu
                p = d * d
                q = p * p
                m2 += p
                m3 += p * d
                m4 += q
                m5 += q * d
            o = out[i, c]
            o[0] = mu
            o[1] = m2 / w
            o[2] = m3 / w
            o[3] = m4 / w
            o[4] = m5 / w
            o[5] = cross
            o[6] = tv


@_compiled
def _upper_abs_sum(spec, start, scale, out):  # pragma: no cover - compiled
    n, n_ch, n_bins = spec.shape
    for i in range(n):
        for c in range(n_ch):
            row = spec[i, c]
            s = 0.0
            for f in range(start, n_bins):
                z = row[f]
                s += np.sqrt(z.real * z.real + z.imag * z.imag)
            out[i, c] = s * scale


def paper8_features(
    x: np.ndarray, *, low: np.ndarray, step: np.ndarray, n_levels: int
) -> np.ndarray:
    """The eight features of every window and channel, ``(n_windows, n_channels, 8)``.

    Parameters
    ----------
    x : ndarray, shape (n_windows, n_channels, n_samples)
    low, step : ndarray, shape (n_channels,)
        Uniform crossing levels ``low + j * step``, ``j = 0 … n_levels-1``, per channel (as
        :func:`feeler.features.paper8.uniform_crossings`).
    n_levels : int

    Examples
    --------
    >>> x = np.sin(np.linspace(0, 20, 400))[None, None]
    >>> F = paper8_features(x, low=np.array([-0.9]), step=np.array([0.1]), n_levels=19)
    >>> bool(np.isclose(F[0, 0, 6], paper8.total_variation(x)[0, 0]))
    True
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    n, n_ch, w = x.shape
    if w == 0:  # the compiled loops read sample 0 and do not check bounds
        raise DataError(f"windows must hold at least one sample, got shape {x.shape}")
    out = np.empty((n, n_ch, 8))
    if n == 0:
        return out
    low = np.ascontiguousarray(low, dtype=np.float64)
    inv = 1.0 / np.ascontiguousarray(step, dtype=np.float64)
    raw = np.empty((n, n_ch, 7))
    _time_domain(x, low, inv, int(n_levels), raw)
    out[..., 0], out[..., 1] = raw[..., 0], raw[..., 1]
    out[..., 2], out[..., 3], out[..., 4] = paper8.standardise(*np.moveaxis(raw[..., :5], -1, 0))
    out[..., 5], out[..., 6] = raw[..., 5], raw[..., 6]
    n_bins = w // 2 + 1
    spec = np.fft.rfft(x, axis=-1)
    upper = np.empty((n, n_ch))
    _upper_abs_sum(spec, n_bins // 2, 1.0 / w, upper)
    out[..., 7] = upper
    return out
