"""The multiband features in one compiled pass per window and channel (numba).

:mod:`feeler.features.multiband` states each feature as a numpy expression over the whole
array; that is the reference. On BorealTC's training windows (about 2000 windows of 16 channels
by 170 samples) each of its two dozen passes allocates and walks a 45 MB temporary, so the
arithmetic waits on memory. Here the windows go through in blocks that stay in cache: numpy
takes the mean (the same pairwise sum as the reference, so the centred samples agree bit for
bit), the sorted samples (numba's sort is several times slower) and the periodogram
(``rfft``, which numba lacks), and one compiled loop per row gathers
the band powers, the spectral shape and the time statistics.

Every sum is numpy's own pairwise summation of the same terms in the same order, and the
logarithms are numpy's, so the features equal the reference bit for bit. That matters more than
it seems: a constant window (a wheel standing still) has features made of rounding residue
(its skewness is about ``1e-13``), and a histogram-binned tree orders those residues; a
different summation order reorders them and changes the trees.
"""

from __future__ import annotations

import math

import numpy as np

from feeler._numba import compiled

__all__ = ["multiband_features"]


_EPS = 1e-12
_BLOCK_ROWS = 1024  # rows of (window, channel) per block: a few hundred kB per temporary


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
        return _block_sum(a, lo, n)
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
    return ret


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
    w = np.hanning(n) if n > 2 else np.ones(n)
    ww = max(float(np.sum(w * w)), _EPS)
    for i in range(0, flat.shape[0], _BLOCK_ROWS):
        xb = flat[i : i + _BLOCK_ROWS]
        m = xb.mean(axis=-1)
        F = np.fft.rfft((xb - m[:, None]) * w, axis=-1)
        P = (F.real**2 + F.imag**2) / ww
        logP = np.log(P[:, 1:] + _EPS)
        _rows(xb, np.sort(xb, axis=-1), m, P, logP, edges, quantiles, raw[i : i + _BLOCK_ROWS])
    # the logarithms by numpy, as the reference takes them
    t = nb + 4  # first time statistic
    log_sd = np.log(raw[:, t + 1])
    out = raw[:, :-1]
    out[:, :nb] = np.log(out[:, :nb] + _EPS)
    out[:, nb + 2] -= np.log(raw[:, -1] + _EPS)
    out[:, t + 1] = log_sd
    out[:, t + 3] = np.log(out[:, t + 3] + _EPS)
    d = t + 4 + nq
    out[:, d] = np.log(out[:, d] + _EPS)
    out[:, d + 1] = np.log(out[:, d + 1] + _EPS) - log_sd
    return np.ascontiguousarray(out).reshape(*lead, out.shape[1])
