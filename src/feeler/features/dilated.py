"""feeler's ``dilated`` features: a few random dilated kernels, proportion of positive values.

MiniRocket's idea (Dempster, Schmidt and Webb 2021) with far fewer kernels. A kernel is 9
taps, three of weight 2 and six of weight -1 (sum 0, so it ignores the signal's level), spread
over ``9 * d`` samples by a dilation ``d``; its convolution with a window, minus a bias, is
positive in some proportion of the window's samples: the feature (PPV, the proportion of
positive values). Dilations are log-spaced from 1 to ``(n_samples - 1) / 8``, so one set of
kernels covers the fine texture of a 4 kHz rod and a 100 Hz IMU's slow motion alike; the
biases are quantiles of each kernel's output over the training windows, the only fitted part.

Per channel, ``n_dilations`` dilations × ``n_kernels`` of the 84 kernels (drawn once by
``random_state``, the same for every channel) × the bias quantiles ``quantiles``; on the
signal and, with ``diff=True``, on its first difference too. The convolution is "same" with
zero padding; the PPV is counted on every ``stride``-th output sample (1 for windows up to
``max_positions`` samples, default :data:`MAX_POSITIONS`, then the smallest stride that keeps
at most that many), so the cost per window is bounded.

:func:`dilated_convolution` and :func:`ppv` are pure functions (compiled, held to a NumPy
reference in the tests); :class:`DilatedKernelFeatures` is the transformer that fits the
biases.

References
----------
A. Dempster, D. F. Schmidt and G. I. Webb, "MiniRocket: a very fast (almost) deterministic
transform for time series classification", KDD 2021.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from feeler._numba import compiled
from feeler._validation import check_int
from feeler.errors import DataError, ParameterError
from feeler.features.extractor import _check_nd

__all__ = [
    "KERNELS",
    "MAX_POSITIONS",
    "DilatedKernelFeatures",
    "dilated_convolution",
    "dilations",
    "ppv",
]

#: The 84 kernels: the positions (of 9) of their three taps of weight 2.
KERNELS = np.array(list(combinations(range(9), 3)), dtype=np.int64)
#: Output samples counted per window and kernel at most by default (longer windows: a stride).
MAX_POSITIONS = 512
#: Fewest samples per window: one kernel at dilation 1 (9 taps).
MIN_SAMPLES = 9


def _check_length(n: int) -> None:
    if n < MIN_SAMPLES:
        raise ParameterError(
            f"dilated kernel features need windows of at least {MIN_SAMPLES} samples (the "
            f"kernels' 9 taps), got {n}; use longer windows (window_s)")


def dilations(n_samples: int, n_dilations: int) -> np.ndarray:
    """Up to ``n_dilations`` distinct dilations, log-spaced from 1 to ``(n_samples - 1) // 8``.

    >>> dilations(4000, 8).tolist()
    [1, 2, 5, 14, 34, 84, 205, 498]
    >>> dilations(170, 8).tolist()
    [1, 2, 3, 5, 8, 13, 21]
    """
    n = check_int("n_samples", n_samples, low=1)
    _check_length(n)
    k = check_int("n_dilations", n_dilations, low=1)
    top = max(1, (n - 1) // 8)
    return np.unique(np.floor(np.logspace(0, np.log2(top), k, base=2)).astype(np.int64))


@compiled
def _convolve(x, d, taps, stride, out):  # pragma: no cover - compiled
    # out[k, j] = 3 * (sum of kernel k's three taps) - (sum of the 9 taps), at sample
    # j * stride: the 9 taps' sum once per sample, then one pass per kernel over a padded copy
    n, n_out = x.shape[0], out.shape[1]
    xp = np.zeros(n + 8 * d)
    xp[4 * d : 4 * d + n] = x
    total = np.zeros(n_out)
    for m in range(9):
        o = m * d
        for j in range(n_out):
            total[j] += xp[j * stride + o]
    for k in range(taps.shape[0]):
        o0, o1, o2 = taps[k, 0] * d, taps[k, 1] * d, taps[k, 2] * d
        for j in range(n_out):
            t = j * stride
            out[k, j] = 3.0 * (xp[t + o0] + xp[t + o1] + xp[t + o2]) - total[j]


@compiled
def _ppv(X, dil, taps, biases, stride, out):  # pragma: no cover - compiled
    # X (w, c, n); taps (n_dil, K, 3); biases (c, n_dil, K, Q); out (w, c, n_dil, K, Q)
    n_pos = (X.shape[2] + stride - 1) // stride
    conv = np.empty((taps.shape[1], n_pos))
    for w in range(X.shape[0]):
        for c in range(X.shape[1]):
            for a in range(dil.shape[0]):
                _convolve(X[w, c], dil[a], taps[a], stride, conv)
                for k in range(taps.shape[1]):
                    for q in range(biases.shape[3]):
                        b = biases[c, a, k, q]
                        count = 0
                        for j in range(n_pos):
                            if conv[k, j] > b:
                                count += 1
                        out[w, c, a, k, q] = count / n_pos


def _stride(n_samples: int, max_positions: int) -> int:
    return max(1, -(-n_samples // max_positions))


def dilated_convolution(x: np.ndarray, dilation: int, kernels: np.ndarray,
                        stride: int = 1) -> np.ndarray:
    """The kernels' "same" convolution with a 1-D signal, zero-padded, every ``stride`` samples.

    Parameters
    ----------
    x : ndarray, shape (n_samples,)
    dilation : int >= 1
    kernels : ndarray of int, shape (n_kernels, 3)
        Rows of :data:`KERNELS`: the positions of each kernel's taps of weight 2.
    stride : int >= 1

    Returns
    -------
    ndarray, shape (n_kernels, ceil(n_samples / stride))
        At output sample ``j``: ``sum_m w_m x[j * stride + (m - 4) * dilation]`` with weights
        2 at the kernel's three positions and -1 elsewhere (0 beyond the window's ends).
    """
    x = np.ascontiguousarray(x, dtype=float)
    if x.ndim != 1:
        raise ParameterError(f"x must be one signal (n_samples,), got shape {x.shape}")
    _check_length(x.shape[0])
    d = check_int("dilation", dilation, low=1)
    s = check_int("stride", stride, low=1)
    taps = _check_kernels(kernels)
    out = np.empty((len(taps), -(-x.shape[0] // s)))
    _convolve(x, d, taps, s, out)
    return out


def _check_kernels(kernels) -> np.ndarray:
    taps = np.ascontiguousarray(kernels, dtype=np.int64)
    if taps.ndim != 2 or taps.shape[1] != 3 or taps.size == 0 or taps.min() < 0 \
            or taps.max() > 8:
        raise ParameterError(
            f"kernels must be rows of three tap positions in 0..8, got shape {taps.shape}")
    return taps


def ppv(X: np.ndarray, dilations: np.ndarray, kernels: np.ndarray, biases: np.ndarray,
        stride: int = 1) -> np.ndarray:
    """Proportion of positive values of each kernel's convolution minus each bias.

    Parameters
    ----------
    X : ndarray, shape (n_windows, n_channels, n_samples)
    dilations : ndarray of int, shape (n_dilations,)
    kernels : ndarray of int, shape (n_dilations, n_kernels, 3)
        The kernels used at each dilation (rows of :data:`KERNELS`).
    biases : ndarray, shape (n_channels, n_dilations, n_kernels, n_biases)
    stride : int >= 1
        Output samples counted: every ``stride``-th.

    Returns
    -------
    ndarray, shape (n_windows, n_channels, n_dilations * n_kernels * n_biases)
        Dilation-major, then kernel, then bias.
    """
    X = np.ascontiguousarray(X, dtype=float)
    dil = np.ascontiguousarray(dilations, dtype=np.int64)
    taps = np.ascontiguousarray(kernels, dtype=np.int64)
    B = np.ascontiguousarray(biases, dtype=float)
    if X.ndim != 3:
        raise ParameterError(f"X must be windows (n_windows, n_channels, n_samples), got {X.shape}")
    _check_length(X.shape[2])
    if taps.ndim != 3 or taps.shape[0] != len(dil) or taps.shape[2] != 3:
        raise ParameterError(
            f"kernels must have shape ({len(dil)}, n_kernels, 3), got {taps.shape}")
    _check_kernels(taps.reshape(-1, 3))
    if B.shape[:3] != (X.shape[1], len(dil), taps.shape[1]):
        raise ParameterError(
            f"biases must have shape ({X.shape[1]}, {len(dil)}, {taps.shape[1]}, n_biases), "
            f"got {B.shape}")
    if dil.min() < 1:
        raise ParameterError(f"dilations must be >= 1, got {dil.tolist()}")
    s = check_int("stride", stride, low=1)
    out = np.empty((*X.shape[:2], len(dil), taps.shape[1], B.shape[3]))
    _ppv(X, dil, taps, B, s, out)
    return out.reshape(*X.shape[:2], -1)


class DilatedKernelFeatures(TransformerMixin, BaseEstimator):
    """PPV features of a few random dilated kernels, their biases fitted on training windows.

    Parameters
    ----------
    n_dilations : int
        Dilations per channel, log-spaced (fewer for short windows: see :func:`dilations`).
    n_kernels : int in [1, 84]
        Kernels per dilation, drawn from the 84 by ``random_state``.
    quantiles : sequence of float in (0, 1)
        Bias quantiles of each kernel's output over the training windows.
    diff : bool
        Also the same kernels on each channel's first difference.
    fit_windows : int
        Training windows (drawn by ``random_state``) whose outputs give the quantiles.
    max_positions : int
        Output samples counted per window and kernel at most (a stride beyond).
    random_state : int, optional
        Seeds the kernels and the windows of the fit; ``None``: numpy's global state.

    Attributes
    ----------
    dilations_ : ndarray of int
    kernels_ : ndarray of int, shape (n_dilations_, n_kernels, 3)
    biases_ : ndarray, shape (n_inputs, n_dilations_, n_kernels, n_quantiles)
        ``n_inputs`` is the channel count, doubled with ``diff``.
    n_samples_, n_channels_, stride_ : int

    Examples
    --------
    >>> X = np.random.default_rng(0).normal(size=(6, 2, 400))
    >>> fx = DilatedKernelFeatures(n_dilations=4, n_kernels=5, random_state=0).fit(X)
    >>> fx.transform(X).shape  # 2 channels x 2 inputs x 4 dilations x 5 kernels x 3 biases
    (6, 240)
    """

    def __init__(self, n_dilations: int = 8, n_kernels: int = 8,
                 quantiles: tuple[float, ...] = (0.25, 0.5, 0.75), diff: bool = True,
                 fit_windows: int = 64, max_positions: int = MAX_POSITIONS,
                 random_state: int | None = None) -> None:
        self.n_dilations = n_dilations
        self.n_kernels = n_kernels
        self.quantiles = quantiles
        self.diff = diff
        self.fit_windows = fit_windows
        self.max_positions = max_positions
        self.random_state = random_state

    def _inputs(self, W: np.ndarray) -> np.ndarray:
        if not self.diff:
            return W
        d = np.diff(W, axis=-1)
        return np.concatenate([W, np.concatenate([d[..., :1], d], axis=-1)], axis=1)

    def fit(self, X, y=None):
        """Draw the kernels and fit each one's bias quantiles on the training windows."""
        W = _check_nd(X)
        n = W.shape[2]
        _check_length(n)
        k = check_int("n_kernels", self.n_kernels, low=1, high=len(KERNELS))
        q = np.asarray(self.quantiles, dtype=float)
        if q.ndim != 1 or q.size == 0 or np.any(q <= 0) or np.any(q >= 1):
            raise ParameterError(f"quantiles must be values in (0, 1), got {self.quantiles!r}")
        m = check_int("fit_windows", self.fit_windows, low=1)
        rng = np.random.default_rng(self.random_state)
        self.dilations_ = dilations(n, self.n_dilations)
        self.kernels_ = np.stack([KERNELS[rng.choice(len(KERNELS), k, replace=False)]
                                  for _ in self.dilations_])
        self.stride_ = _stride(n, check_int("max_positions", self.max_positions, low=1))
        pick = rng.choice(len(W), min(m, len(W)), replace=False)
        V = self._inputs(W[np.sort(pick)])
        self.biases_ = np.empty((V.shape[1], len(self.dilations_), k, q.size))
        for c in range(V.shape[1]):
            for a, d in enumerate(self.dilations_):
                out = np.concatenate([dilated_convolution(v, d, self.kernels_[a], self.stride_)
                                      for v in V[:, c]], axis=1)
                self.biases_[c, a] = np.quantile(out, q, axis=1).T
        self.n_samples_, self.n_channels_ = n, W.shape[1]
        return self

    def transform(self, X) -> np.ndarray:
        """Features, shape ``(n_windows, n_inputs * n_dilations_ * n_kernels * n_quantiles)``."""
        check_is_fitted(self, "biases_")
        W = _check_nd(X)
        if W.shape[1:] != (self.n_channels_, self.n_samples_):
            raise DataError(
                f"DilatedKernelFeatures was fitted on windows of {self.n_channels_} channel(s) "
                f"x {self.n_samples_} samples, got {W.shape[1]} x {W.shape[2]}")
        F = ppv(self._inputs(W), self.dilations_, self.kernels_, self.biases_, self.stride_)
        return F.reshape(len(W), -1)

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.three_d_array = True
        return tags
