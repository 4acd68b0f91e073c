"""The multiscale features in compiled passes over blocks of windows (numba).

:func:`feeler.features.multiscale.multiscale_reference` states the block in numpy over the
whole array; that is the reference. It gathers every frame of every window into one array,
then takes a dozen passes over it (means, products, powers) and loops over the bands in Python;
on a 1 s window at 4 kHz most of its time is that per-call machinery, on thousands of windows
it is memory traffic through temporaries far larger than the cache. Here everything that
depends only on the window length (the frames' starts, the Hann window and its power, the band
edges) is computed once per length (:func:`multiscale_plan`), and the windows go through in
blocks that stay in cache:

1. one compiled pass centres each frame on its mean and applies the window;
2. numpy's ``rfft`` of the block's frames (numba has no FFT; numpy's and scipy's agree bit for
   bit, and a row's transform does not depend on the rows beside it);
3. one compiled pass turns the spectra into powers and sums them into the 24 Welch bands, the
   6 coarse bands of every frame and every frame's energy (not yet logarithms);
4. numpy takes the logarithms in one call and scipy the DCT of the bands, as the reference;
5. one compiled pass gathers the cepstra, the fluctuations over frames and the energy's
   spread and peak.

Every sum is the reference's own: numpy's pairwise summation along the bins and the frames'
samples (:func:`feeler.features._multiband_fused._pairwise_sum`), and a running sum across
frames, as numpy reduces an axis that is not the last. With the logarithms, the FFT and the DCT
computed by the same numpy and scipy functions, the features equal the reference bit for bit
(held to it in ``tests/features/test_multiscale.py``): the trees' thresholds see the same
numbers as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.fft import dct

from feeler._numba import compiled
from feeler.features._bands import cached_log_edges
from feeler.features._multiband_fused import _pairwise_sum

__all__ = ["MultiscalePlan", "multiscale_features", "multiscale_plan"]

_EPS = 1e-12
_BLOCK_VALUES = 1 << 17  # frame samples per block: 1 MB of frames, 1 MB of spectra

_compiled = compiled(error_model="numpy")


@dataclass(frozen=True, eq=False)
class MultiscalePlan:
    """What the multiscale block of windows of one length needs, computed once.

    Attributes
    ----------
    n_samples, frame, n_frames : int
        Window length, frame length and frames per window (hop ``frame // 2``).
    starts : ndarray of int, shape (n_frames,)
        First sample of every frame.
    window : ndarray, shape (frame,)
        ``np.hanning(frame)``.
    window_power : float
        ``sum(window**2)``.
    edges, coarse_edges : ndarray of int, shapes (n_bands + 1,), (n_coarse + 1,)
        Log-spaced band edges over the ``frame // 2 + 1`` bins of a frame's spectrum.
    n_cepstra : int
    """

    n_samples: int
    frame: int
    n_frames: int
    starts: np.ndarray
    window: np.ndarray
    window_power: float
    edges: np.ndarray
    coarse_edges: np.ndarray
    n_cepstra: int

    @property
    def n_features(self) -> int:
        """Features per channel: bands, cepstra, fluctuations, energy std and peak."""
        return len(self.edges) - 1 + self.n_cepstra + len(self.coarse_edges) - 1 + 2


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


def multiscale_plan(
    n_samples: int, frame: int, n_bands: int, n_cepstra: int, n_coarse: int
) -> MultiscalePlan:
    """The :class:`MultiscalePlan` of windows of ``n_samples``.

    Parameters
    ----------
    n_samples : int
        Window length, at least ``frame``.
    frame : int
        Frame length (:func:`feeler.features.multiscale.frame_length`).
    n_bands, n_cepstra, n_coarse : int
        Welch bands, cepstral coefficients kept (``n_cepstra < n_bands``), coarse bands.
    """
    hop = frame // 2
    starts = hop * np.arange(1 + (n_samples - frame) // hop, dtype=np.int64)
    w = np.hanning(frame)
    n_bins = frame // 2 + 1
    return MultiscalePlan(
        n_samples=n_samples, frame=frame, n_frames=len(starts), starts=_readonly(starts),
        window=_readonly(w), window_power=float(np.sum(w * w)),
        edges=cached_log_edges(n_bins, n_bands),
        coarse_edges=cached_log_edges(n_bins, n_coarse),
        n_cepstra=n_cepstra,
    )


def _public_dct(a: np.ndarray) -> np.ndarray:
    return dct(a, type=2, norm="ortho", axis=-1)


def _bands_dct():
    """The reference's DCT-II (orthonormal, last axis) of 2-D float64 arrays: scipy's pocketfft
    kernel called directly where this scipy has it and it gives the public function's bits on a
    test array (for one window, ``scipy.fft.dct``'s dispatch costs several times the 24-point
    transform), else ``scipy.fft.dct`` itself."""
    try:
        from scipy.fft._pocketfft import pypocketfft

        def direct(a: np.ndarray) -> np.ndarray:
            return pypocketfft.dct(a, 2, (a.ndim - 1,), 1, None, 1, None)

        test = np.random.default_rng(0).normal(size=(3, 24)) * 10.0
        if np.array_equal(direct(test), _public_dct(test)):
            return direct
    except (ImportError, AttributeError, TypeError, ValueError, RuntimeError):
        pass
    return _public_dct


_dct = _bands_dct()


@_compiled
def _frames(x, starts, w, running, out):  # pragma: no cover - compiled
    """``out[r * n_frames + f] = (frame - mean(frame)) * w`` for frame ``f`` of row ``r``.

    The frame's sum is pairwise, or with ``running`` a running sum over its samples: the
    reference gathers the frames of several rows with the rows innermost in memory, and
    numpy then sums each frame across its samples one by one.
    """
    n_frames, L = starts.shape[0], w.shape[0]
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    for r in range(x.shape[0]):
        row = x[r]
        for f in range(n_frames):
            s = starts[f]
            if running:
                m = 0.0
                for k in range(L):
                    m += row[s + k]
                m /= L
            else:
                m = _pairwise_sum(row, s, L, fr, pa) / L
            o = out[r * n_frames + f]
            for k in range(L):
                o[k] = (row[s + k] - m) * w[k]


@_compiled
def _band_means(p, edges, o, at):  # pragma: no cover - compiled
    """``o[at + b] = mean(p[edges[b]:edges[b + 1]])`` (an empty band repeats the one below)."""
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    for b in range(edges.shape[0] - 1):
        lo, hi = edges[b], edges[b + 1]
        if lo >= hi:
            o[at + b] = o[at + b - 1] if b else 0.0
        else:
            o[at + b] = _pairwise_sum(p, lo, hi - lo, fr, pa) / (hi - lo)


@_compiled
def _powers(F, n_frames, window_power, edges, coarse, raw):  # pragma: no cover - compiled
    """Pre-logarithm values of each row into ``raw[r]``: the Welch band means, then the coarse
    band means of every frame (frame-major), then every frame's energy (bins 1 and up)."""
    n_bins = F.shape[1]
    nb, nc = edges.shape[0] - 1, coarse.shape[0] - 1
    S = np.empty((n_frames, n_bins))
    acc = np.empty(n_bins)
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    for r in range(raw.shape[0]):
        for f in range(n_frames):
            spec = F[r * n_frames + f]
            for k in range(n_bins):
                c = spec[k]
                S[f, k] = (c.real * c.real + c.imag * c.imag) / window_power
        for k in range(n_bins):  # numpy's sum over a leading axis: a running sum over frames
            acc[k] = 0.0
        for f in range(n_frames):
            for k in range(n_bins):
                acc[k] += S[f, k]
        for k in range(n_bins):
            acc[k] /= n_frames
        o = raw[r]
        _band_means(acc, edges, o, 0)
        for f in range(n_frames):
            _band_means(S[f], coarse, o, nb + f * nc)
            o[nb + n_frames * nc + f] = _pairwise_sum(S[f], 1, n_bins - 1, fr, pa)


@_compiled
def _gather(logs, cep, n_frames, n_bands, n_cepstra, n_coarse, out):  # pragma: no cover
    """The features of each row from the logarithms of :func:`_powers` and the bands' DCT."""
    tmp = np.empty(n_frames)
    fr = np.empty((64, 3), dtype=np.int64)
    pa = np.empty(64)
    e0 = n_bands + n_frames * n_coarse
    for r in range(out.shape[0]):
        g, o = logs[r], out[r]
        for b in range(n_bands):
            o[b] = g[b]
        for k in range(n_cepstra):
            o[n_bands + k] = cep[r, 1 + k]
        j = n_bands + n_cepstra
        for b in range(n_coarse):  # std over frames: running sums, as numpy's leading axis
            s = 0.0
            for f in range(n_frames):
                s += g[n_bands + f * n_coarse + b]
            mu = s / n_frames
            s = 0.0
            for f in range(n_frames):
                d = g[n_bands + f * n_coarse + b] - mu
                s += d * d
            o[j + b] = math.sqrt(s / n_frames)
        j += n_coarse
        mu = _pairwise_sum(g, e0, n_frames, fr, pa) / n_frames  # std along the last axis
        for f in range(n_frames):
            d = g[e0 + f] - mu
            tmp[f] = d * d
        o[j] = math.sqrt(_pairwise_sum(tmp, 0, n_frames, fr, pa) / n_frames)
        for f in range(n_frames):
            tmp[f] = g[e0 + f]
        srt = np.sort(tmp)
        h = n_frames // 2
        med = srt[h] if n_frames % 2 else (srt[h - 1] + srt[h]) / 2.0
        o[j + 1] = srt[n_frames - 1] - med


def multiscale_features(x: np.ndarray, plan: MultiscalePlan) -> np.ndarray:
    """The multiscale features of every row of ``x``, as
    :func:`feeler.features.multiscale.multiscale_reference` computes them.

    Parameters
    ----------
    x : ndarray, shape (..., plan.n_samples)
    plan : MultiscalePlan

    Returns
    -------
    ndarray, shape (..., plan.n_features)
        Equal to the numpy reference bit for bit.
    """
    x = np.asarray(x, dtype=np.float64)
    lead = x.shape[:-1]
    flat = np.ascontiguousarray(x.reshape(-1, plan.n_samples))
    nf, L = plan.n_frames, plan.frame
    nb, nc = len(plan.edges) - 1, len(plan.coarse_edges) - 1
    out = np.empty((flat.shape[0], plan.n_features))
    rows = max(1, _BLOCK_VALUES // (nf * L))
    frames = np.empty((min(rows, flat.shape[0]) * nf, L))
    running = flat.shape[0] > 1  # the reference's frame sums (see _frames)
    for i in range(0, flat.shape[0], rows):
        xb = flat[i : i + rows]
        fb = frames[: len(xb) * nf]
        _frames(xb, plan.starts, plan.window, running, fb)
        F = np.fft.rfft(fb, axis=-1)
        raw = np.empty((len(xb), nb + nf * nc + nf))
        _powers(F, nf, plan.window_power, plan.edges, plan.coarse_edges, raw)
        logs = np.log(raw + _EPS)
        cep = _dct(logs[:, :nb])
        _gather(logs, cep, nf, nb, plan.n_cepstra, nc, out[i : i + rows])
    return out.reshape(*lead, plan.n_features)
