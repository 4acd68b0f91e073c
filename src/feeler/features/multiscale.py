"""feeler's ``multiscale`` features: a frame-averaged (Welch) spectrum of contact vibration.

A contact signal — a rod's accelerometer dragged over the floor at 4 kHz, a whisker brushing it
at 2 kHz — is a texture: its class lives in the fine shape of its spectrum and in how that
spectrum comes and goes as joints, stones or fibres pass. One periodogram of the whole window
(the ``multiband`` set) estimates each bin from one sample of it, so its fine detail is mostly
noise. Here the window is cut into half-overlapping Hann frames, and per channel:

- ``wband0..23``: log mean power in 24 log-spaced bands of the frame-averaged power
  spectrum (Welch's estimate: each bin the mean of ``n_frames`` periodograms, far less noisy);
- ``cep1..12``: the cepstrum of those bands, the DCT-II (orthonormal) of the 24 log powers
  without its 0th term (the level, already in the bands): the spectral envelope's shape in
  decorrelated coefficients, as MFCCs are for speech;
- ``mod0..5``: the standard deviation over frames of the log power in 6 coarse log-spaced
  bands: how much each part of the spectrum fluctuates within the window (a joint struck once
  per metre, gravel against a smooth floor);
- ``energy_std``, ``energy_peak``: the standard deviation of the frames' log energy and its
  maximum minus its median (impulsiveness).

Frames are ``2**floor(log2(n / 4))`` samples, between 64 and 1024 (a 1 s window at 4 kHz: 512
samples, 14 frames; at 2 kHz 0.5 s: 128 samples, 14 frames), hop half a frame. Below
:data:`MIN_SAMPLES` (256) samples a window has too few frames long enough to resolve 24 bands;
:class:`~feeler.features.MultibandFeatures` with ``multiscale="auto"`` then leaves the block
out (a 100 Hz IMU's 1.7 s windows), and these functions refuse such windows.

All pure functions of ``x`` with shape ``(..., n_samples)``, time on the last axis.

References
----------
P. Welch, "The use of fast Fourier transform for the estimation of power spectra", IEEE Trans.
Audio Electroacoustics 15 (1967). S. Davis and P. Mermelstein, "Comparison of parametric
representations for monosyllabic word recognition", IEEE Trans. ASSP 28 (1980) (cepstra).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.fft import dct, rfft

from feeler._validation import check_int
from feeler.errors import ParameterError
from feeler.features import _multiscale_fused
from feeler.features._bands import log_bands
from feeler.features.sets import FitState, feature_set

__all__ = [
    "MIN_SAMPLES",
    "MULTISCALE_NAMES",
    "frame_length",
    "multiscale",
    "multiscale_reference",
    "welch_power",
]

#: Fewest samples per window the block accepts (four frames of 64 samples at least).
MIN_SAMPLES = 256
N_BANDS, N_CEPSTRA, N_COARSE = 24, 12, 6
_MIN_FRAME, _MAX_FRAME = 64, 1024
_EPS = 1e-12
MULTISCALE_NAMES = (
    *(f"wband{b}" for b in range(N_BANDS)),
    *(f"cep{k}" for k in range(1, N_CEPSTRA + 1)),
    *(f"mod{b}" for b in range(N_COARSE)),
    "energy_std",
    "energy_peak",
)


def _check_length(n: int) -> None:
    if n < MIN_SAMPLES:
        raise ParameterError(
            f"multiscale features need windows of at least {MIN_SAMPLES} samples "
            f"(frames of {_MIN_FRAME}), got {n}; use longer windows (window_s) or the "
            "'multiband' features alone"
        )


def frame_length(n_samples: int) -> int:
    """Frame length for a window of ``n_samples``: ``2**floor(log2(n / 4))`` in [64, 1024].

    >>> frame_length(4000), frame_length(1000), frame_length(16000)
    (512, 128, 1024)
    """
    n = check_int("n_samples", n_samples, low=1)
    _check_length(n)
    return int(min(_MAX_FRAME, max(_MIN_FRAME, 2 ** int(np.floor(np.log2(n / 4))))))


def welch_power(x: np.ndarray, frame: int | None = None) -> np.ndarray:
    """Power spectra of half-overlapping Hann frames of ``x``.

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
    frame : int, optional
        Frame length, default :func:`frame_length` of ``n_samples``.

    Returns
    -------
    ndarray, shape (..., n_frames, frame // 2 + 1)
        ``|rfft(hann * (frame - mean(frame)))|**2 / sum(hann**2)`` per frame; the mean over
        ``n_frames`` is Welch's estimate of the power spectrum.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[-1]
    L = frame_length(n) if frame is None else check_int("frame", frame, low=2, high=n)
    hop = L // 2
    starts = hop * np.arange(1 + (n - L) // hop)
    frames = x[..., starts[:, None] + np.arange(L)]
    frames = frames - frames.mean(axis=-1, keepdims=True)
    w = np.hanning(L)
    F = rfft(frames * w, axis=-1)
    return (F.real**2 + F.imag**2) / float(np.sum(w * w))


@feature_set("multiscale", names=MULTISCALE_NAMES)
def multiscale(x: np.ndarray, state: FitState | None = None) -> np.ndarray:
    """The 44 ``multiscale`` features of every row of ``x`` (``state`` is not used).

    Computed in compiled passes over blocks of windows
    (:mod:`feeler.features._multiscale_fused`), equal to :func:`multiscale_reference`, the
    numpy statement of the block, bit for bit.

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
        At least :data:`MIN_SAMPLES` samples.

    Returns
    -------
    ndarray, shape (..., 44)
        In the order of :data:`MULTISCALE_NAMES`: 24 Welch log band powers, 12 cepstral
        coefficients, 6 band fluctuations over frames, frame-energy std and peak.

    Raises
    ------
    ParameterError
        For windows shorter than :data:`MIN_SAMPLES`.

    Examples
    --------
    A 500 Hz sine at 4 kHz (512-sample frames, 7.8 Hz per bin: bin 64) puts its power in
    band 18, bins 64 to 80:

    >>> t = np.arange(4000) / 4000.0
    >>> f = multiscale(np.sin(2 * np.pi * 500 * t))
    >>> f.shape, int(np.argmax(f[:24]))
    ((44,), 18)
    """
    x = np.asarray(x, dtype=float)
    return _multiscale_fused.multiscale_features(x, _plan(x.shape[-1]))


@lru_cache(maxsize=32)
def _plan(n_samples: int) -> _multiscale_fused.MultiscalePlan:
    """The compiled path's plan for windows of ``n_samples`` (once per length)."""
    return _multiscale_fused.multiscale_plan(
        n_samples, frame_length(n_samples), N_BANDS, N_CEPSTRA, N_COARSE)


def multiscale_reference(x: np.ndarray) -> np.ndarray:
    """:func:`multiscale` in numpy over the whole array: the reference the compiled path is
    held to (the same 44 features, the same shapes and errors)."""
    x = np.asarray(x, dtype=float)
    _check_length(x.shape[-1])
    S = welch_power(x)  # (..., n_frames, n_bins)
    bands = log_bands(S.mean(axis=-2), N_BANDS)
    cepstra = dct(bands, type=2, norm="ortho", axis=-1)[..., 1 : N_CEPSTRA + 1]
    fluct = log_bands(S, N_COARSE).std(axis=-2)
    energy = np.log(S[..., 1:].sum(axis=-1) + _EPS)  # (..., n_frames)
    peak = energy.max(axis=-1) - np.median(energy, axis=-1)
    return np.concatenate(
        [bands, cepstra, fluct, energy.std(axis=-1)[..., None], peak[..., None]], axis=-1
    )
