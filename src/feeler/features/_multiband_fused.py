"""The multiband features in compiled passes over blocks of windows (numba).

:mod:`feeler.features.multiband` states each feature as a numpy expression over the whole
array; that is the reference. On BorealTC's training windows (about 2000 windows of 16 channels
by 170 samples) each of its two dozen passes allocates and walks a 45 MB temporary, so the
arithmetic waits on memory; on one 1 s rod window live, most of its time is per-call machinery.
Here the windows go through in blocks of about 1 MB that stay in cache: a compiled pass centres
each row on its mean and applies the window (computed once per length), numpy's ``rfft`` gives
the spectrum (numba has none), a compiled pass the periodogram, numpy the logarithms of its
bins and the sorted samples (numba's sort is several times slower, and a quickselect's branches
are mispredicted on noise), and one compiled loop per row gathers the band powers, the spectral
shape and the time statistics; the remaining logarithms are taken by numpy in one call.

Every sum is numpy's own pairwise summation of the same terms in the same order, and the
logarithms are numpy's, so the features equal the reference bit for bit. That matters more than
it seems: a constant window (a wheel standing still) has features made of rounding residue
(its skewness is about ``1e-13``), and a histogram-binned tree orders those residues; a
different summation order reorders them and changes the trees.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from feeler._numba import compiled

__all__ = ["multiband_features"]


_EPS = 1e-12
_BLOCK_VALUES = 1 << 17  # samples per block of rows: about 1 MB per temporary, in cache


_compiled = compiled(error_model="numpy")


@_compiled
def _block_sum(a, lo, n):  # pragma: no cover - compiled
    """numpy's pairwise sum of ``a[lo:lo + n]`` for ``n <= 128``: eight lanes, then the rest."""
    if n < 8:
        res = 0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        j = lo + i
        r0 += a[j]
        r1 += a[j + 1]
        r2 += a[j + 2]
        r3 += a[j + 3]
        r4 += a[j + 4]
        r5 += a[j + 5]
        r6 += a[j + 6]
        r7 += a[j + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@_compiled
def _pairwise_sum(a, lo, n, frames, partial):  # pragma: no cover - compiled
    """``a[lo:lo + n].sum()`` as numpy adds it, the same bits.

    numpy sums blocks of at most 128 in eight lanes and splits longer runs in two halves (the
    first a multiple of 8 long), adding the halves' sums. The recursion is unrolled onto the
    ``frames`` (int, ``(64, 3)``: start, length, stage) and ``partial`` (float, ``(64,)``: the
    first half's sum) stacks, because numba's disk cache does not reload recursive functions.
    """
    if n <= 128:
        return 0.0 + _block_sum(a, lo, n)  # numpy adds to its identity: -0.0 sums to 0.0
    sp = 0
    frames[0, 0], frames[0, 1], frames[0, 2] = lo, n, 0
    ret = 0.0
    while sp >= 0:
        f_lo, f_n, stage = frames[sp, 0], frames[sp, 1], frames[sp, 2]
        if f_n <= 128:
            ret = _block_sum(a, f_lo, f_n)
            sp -= 1
            continue
        n2 = f_n // 2
        n2 -= n2 % 8
        if stage == 0:  # sum the first half
            frames[sp, 2] = 1
            sp += 1
            frames[sp, 0], frames[sp, 1], frames[sp, 2] = f_lo, n2, 0
        elif stage == 1:  # first half in ret: sum the second
            partial[sp] = ret
            frames[sp, 2] = 2
            sp += 1
            frames[sp, 0], frames[sp, 1], frames[sp, 2] = f_lo + n2, f_n - n2, 0
        else:
            ret = partial[sp] + ret
            sp -= 1
    return 0.0 + ret


@_compiled
def _rows(x, xs, m, P, logP, edges, quant, raw):  # pragma: no cover - compiled
    """Pre-logarithm features of each row into ``raw[r]`` (columns of the output, logarithms not yet
    taken; the last column the mean power for the flatness).

    ``x[r]`` the samples, ``xs[r]`` sorted, ``m[r]`` their mean, ``P[r]`` the periodogram,
    ``logP[r] = log(P[r, 1:] + eps)``. Every sum is :func:`_pairwise_sum` over the same terms,
    in the same order, as the numpy reference.
    """
    n_rows, n = x.shape
    n_bins = P.shape[1]
    n_bands = edges.shape[0] - 1
    n_q = quant.shape[0]
    L = n_bins - 1  # bins 1 .. n_bins-1 for the spectral shape (DC left out)
    nn = max(L, 1)
    tmp = np.empty(max(n, n_bins))
    tmp2 = np.empty(max(n, n_bins))
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    for r in range(n_rows):
        p = P[r]
        o = raw[r]
        # band means (the log is taken afterwards)
        for b in range(n_bands):
            lo, hi = edges[b], edges[b + 1]
            if lo >= hi:
                o[b] = o[b - 1] if b else 0.0
            else:
                o[b] = _pairwise_sum(p, lo, hi - lo, fr, pa) / (hi - lo)
        # spectral shape: centroid, bandwidth, mean log power, 85 % roll-off
        for k in range(L):
            tmp[k] = p[k + 1] * ((k + 1) / nn)
        psum = _pairwise_sum(p, 1, L, fr, pa)
        tot = psum + _EPS
        c = _pairwise_sum(tmp, 0, L, fr, pa) / tot
        cum = 0.0
        roll = 0
        thresh = 0.85 * tot
        for k in range(L):
            v = p[k + 1]
            d = (k + 1) / nn - c
            tmp[k] = v * (d * d)
            cum += v
            if cum < thresh:
                roll += 1
        j = n_bands
        o[j] = c
        o[j + 1] = math.sqrt(_pairwise_sum(tmp, 0, L, fr, pa) / tot)
        o[j + 2] = _pairwise_sum(logP[r], 0, L, fr, pa) / L
        o[j + 3] = roll / nn
        o[-1] = psum / L
        # time statistics
        row = x[r]
        mu = m[r]
        for t in range(n):
            e = row[t] - mu
            tmp[t] = e * e
        sd = math.sqrt(_pairwise_sum(tmp, 0, n, fr, pa) / n) + _EPS
        inv = 1.0 / sd
        cross = 0
        neg_prev = False
        for t in range(n):
            z = (row[t] - mu) * inv
            zz = z * z
            tmp[t] = zz * z
            tmp2[t] = zz * zz
            neg = math.copysign(1.0, z) < 0.0  # numpy's signbit
            if t and neg != neg_prev:
                cross += 1
            neg_prev = neg
        j = n_bands + 4
        o[j] = mu
        o[j + 1] = sd
        o[j + 2] = _pairwise_sum(tmp, 0, n, fr, pa) / n
        o[j + 3] = _pairwise_sum(tmp2, 0, n, fr, pa) / n
        srt = xs[r]
        for i in range(n_q):
            pos = (n - 1) * quant[i]
            lo = int(math.floor(pos))
            hi = min(lo + 1, n - 1)
            frac = pos - lo
            q = srt[lo] * (1.0 - frac) + srt[hi] * frac
            o[j + 4 + i] = (q - mu) / sd
        j += 4 + n_q
        if n > 1:
            for t in range(n - 1):
                dd = row[t + 1] - row[t]
                tmp[t] = dd
                tmp2[t] = abs(dd)
            dm = _pairwise_sum(tmp, 0, n - 1, fr, pa) / (n - 1)
            for t in range(n - 1):
                dd = tmp[t] - dm
                tmp[t] = dd * dd
            o[j] = math.sqrt(_pairwise_sum(tmp, 0, n - 1, fr, pa) / (n - 1))
            o[j + 1] = _pairwise_sum(tmp2, 0, n - 1, fr, pa) / (n - 1)
            o[j + 2] = cross / (n - 1)
        else:  # the reference's zero difference
            o[j] = 0.0
            o[j + 1] = 0.0
            o[j + 2] = 0.0 * mu


@_compiled
def _centre(x, w, m, out):  # pragma: no cover - compiled
    """``m[r]`` the mean of row ``r`` (numpy's pairwise sum), ``out[r] = (x[r] - m[r]) * w``."""
    n = x.shape[1]
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    for r in range(x.shape[0]):
        row = x[r]
        mu = _pairwise_sum(row, 0, n, fr, pa) / n
        m[r] = mu
        o = out[r]
        for t in range(n):
            o[t] = (row[t] - mu) * w[t]


@_compiled
def _power(F, ww, P, shifted):  # pragma: no cover - compiled
    """The periodogram ``P = |F|**2 / ww`` and ``shifted = P[:, 1:] + eps`` (its log's argument)."""
    for r in range(F.shape[0]):
        f, p, q = F[r], P[r], shifted[r]
        for k in range(F.shape[1]):
            c = f[k]
            v = (c.real * c.real + c.imag * c.imag) / ww
            p[k] = v
            if k:
                q[k - 1] = v + _EPS


@_compiled
def _log_arguments(raw, nb, nq, out):  # pragma: no cover - compiled
    """What the reference takes the logarithm of, per row of :func:`_rows`'s ``raw``: the band
    means, the mean power, the std, the fourth moment, the difference's std and mean |diff|
    (each plus eps but the std, which has it already)."""
    t, d = nb + 4, nb + 8 + nq
    for r in range(raw.shape[0]):
        a, o = raw[r], out[r]
        for b in range(nb):
            o[b] = a[b] + _EPS
        o[nb] = a[a.shape[0] - 1] + _EPS
        o[nb + 1] = a[t + 1]
        o[nb + 2] = a[t + 3] + _EPS
        o[nb + 3] = a[d] + _EPS
        o[nb + 4] = a[d + 1] + _EPS


@_compiled
def _finish(raw, logs, nb, nq, out):  # pragma: no cover - compiled
    """The features from :func:`_rows`'s ``raw`` and the logarithms of
    :func:`_log_arguments`, in the order of the numpy reference."""
    t, d = nb + 4, nb + 8 + nq
    for r in range(raw.shape[0]):
        a, g, o = raw[r], logs[r], out[r]
        for j in range(out.shape[1]):
            o[j] = a[j]
        for b in range(nb):
            o[b] = g[b]
        o[nb + 2] = a[nb + 2] - g[nb]
        o[t + 1] = g[nb + 1]
        o[t + 3] = g[nb + 2]
        o[d] = g[nb + 3]
        o[d + 1] = g[nb + 4] - g[nb + 1]


@lru_cache(maxsize=32)
def _window(n: int) -> tuple[np.ndarray, float]:
    """The periodogram's window of ``n`` samples (read-only) and its power, as the reference's."""
    w = np.hanning(n) if n > 2 else np.ones(n)
    w.setflags(write=False)
    return w, max(float(np.sum(w * w)), _EPS)


def multiband_features(
    x: np.ndarray, *, edges: np.ndarray, quantiles: np.ndarray
) -> np.ndarray:
    """``n_bands`` log band powers, 4 spectral-shape and 12 time features of every row.

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
        At least one sample.
    edges : ndarray of int, shape (n_bands + 1,)
        Band edges over the periodogram bins (:func:`feeler.features._bands.log_edges`).
    quantiles : ndarray, shape (5,)
        Quantile levels in [0, 1].

    Returns
    -------
    ndarray, shape (..., n_bands + 16)
        The columns of :func:`feeler.features.multiband.multiband`, equal to its numpy
        reference bit for bit.
    """
    x = np.asarray(x, dtype=np.float64)
    lead, n = x.shape[:-1], x.shape[-1]
    flat = np.ascontiguousarray(x.reshape(-1, n))
    edges = np.ascontiguousarray(edges, dtype=np.int64)
    quantiles = np.ascontiguousarray(quantiles, dtype=np.float64)
    nb, nq = len(edges) - 1, len(quantiles)
    raw = np.empty((flat.shape[0], nb + 4 + 7 + nq + 1))
    w, ww = _window(n)
    n_bins = n // 2 + 1
    rows = max(1, _BLOCK_VALUES // n)
    for i in range(0, flat.shape[0], rows):
        xb = flat[i : i + rows]
        m = np.empty(len(xb))
        c = np.empty_like(xb)
        _centre(xb, w, m, c)
        F = np.fft.rfft(c, axis=-1)
        P = np.empty((len(xb), n_bins))
        logP = np.empty((len(xb), n_bins - 1))
        _power(F, ww, P, logP)
        np.log(logP, out=logP)
        _rows(xb, np.sort(xb, axis=-1), m, P, logP, edges, quantiles, raw[i : i + rows])
    # the logarithms by numpy, as the reference takes them, in one call
    logs = np.empty((flat.shape[0], nb + 5))
    _log_arguments(raw, nb, nq, logs)
    np.log(logs, out=logs)
    out = np.empty((flat.shape[0], nb + 4 + 7 + nq))
    _finish(raw, logs, nb, nq, out)
    return out.reshape(*lead, out.shape[1])
