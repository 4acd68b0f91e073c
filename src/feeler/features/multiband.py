"""feeler's ``multiband`` features: log band powers on log-spaced bands, spectral shape, robust
time statistics, and derived channels (IMU magnitudes, wheel speed and load).

Pure functions of windows with time on the last axis, ``x`` of shape ``(..., n_samples)``, and
:class:`MultibandFeatures`, the transformer behind ``--model feeler``: it adds the derived
channels it recognises by name, then computes the ``multiband`` set on every channel.

Log-spaced bands give a few bins to the low frequencies (body motion, wheel load) and many to
the high ones (texture vibration), so one set of 12 bands serves a 100 Hz IMU and a 4 kHz rod
alike. Every amplitude feature is a logarithm: a change of gain or speed shifts it, it does
not stretch it, which trees and linear models both handle well.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted

from feeler._validation import check_int
from feeler.errors import DataError, ParameterError
from feeler.features import _multiband_fused
from feeler.features._bands import cached_log_edges, log_bands
from feeler.features.extractor import _check_nd
from feeler.features.multiscale import MIN_SAMPLES, MULTISCALE_NAMES
from feeler.features.multiscale import multiscale as multiscale_features
from feeler.features.sets import FitState, feature_set

__all__ = [
    "MULTIBAND_NAMES",
    "MultibandFeatures",
    "derive_channels",
    "log_band_powers",
    "multiband",
    "robust_time_stats",
    "spectral_shape",
]

_EPS = 1e-12
N_LOG_BANDS = 12
_QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
_QUANTILE_LEVELS = np.asarray(_QUANTILES)
_QUANTILE_LEVELS.setflags(write=False)
MULTIBAND_NAMES = (
    *(f"logband{b}" for b in range(N_LOG_BANDS)),
    "centroid", "bandwidth", "log_flatness", "rolloff85",
    "mean", "log_std", "skewness", "log_kurtosis",
    *(f"q{int(q * 100):02d}_z" for q in _QUANTILES),
    "log_diff_std", "log_diff_ratio", "zero_crossings",
)


def _periodogram(x: np.ndarray) -> np.ndarray:
    n = x.shape[-1]
    w = np.hanning(n) if n > 2 else np.ones(n)
    d = x - x.mean(axis=-1, keepdims=True)
    F = np.fft.rfft(d * w, axis=-1)
    return (F.real**2 + F.imag**2) / max(float(np.sum(w * w)), _EPS)


def log_band_powers(x: np.ndarray, *, n_bands: int = N_LOG_BANDS) -> np.ndarray:
    """Log mean power in ``n_bands`` log-spaced bands from the first bin to Nyquist.

    Parameters
    ----------
    x : ndarray, shape (..., n_samples)
    n_bands : int

    Returns
    -------
    ndarray, shape (..., n_bands)
        Natural log of power (units of ``x`` squared per bin); a band beyond the last bin
        (very short windows) repeats the last band's power.
    """
    check_int("n_bands", n_bands, low=1)
    return log_bands(_periodogram(x), n_bands)


def spectral_shape(x: np.ndarray) -> np.ndarray:
    """Centroid, bandwidth (fractions of Nyquist), log flatness, 85 % roll-off (fraction).

    Returns
    -------
    ndarray, shape (..., 4)
    """
    return _shape(_periodogram(x))


def _shape(P: np.ndarray) -> np.ndarray:
    P = P[..., 1:]
    n = max(P.shape[-1], 1)
    f = np.arange(1, P.shape[-1] + 1) / n
    tot = P.sum(axis=-1) + _EPS
    c = (P * f).sum(axis=-1) / tot
    bw = np.sqrt((P * (f - c[..., None]) ** 2).sum(axis=-1) / tot)
    logp = np.log(P + _EPS)
    flat = logp.mean(axis=-1) - np.log(P.mean(axis=-1) + _EPS)
    roll = (np.cumsum(P, axis=-1) < 0.85 * tot[..., None]).sum(axis=-1) / n
    return np.stack([c, bw, flat, roll], axis=-1)


def _quantiles(x: np.ndarray) -> np.ndarray:
    """``np.quantile(x, _QUANTILES, axis=-1)`` (its default "linear" method), quantiles last.

    One sort of each (short) window and a fixed interpolation: several times faster than
    ``np.quantile``'s partitions when there are many short windows.
    """
    n = x.shape[-1]
    xs = np.sort(x, axis=-1)
    pos = (n - 1) * np.asarray(_QUANTILES)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, n - 1)
    frac = pos - lo
    return xs[..., lo] * (1.0 - frac) + xs[..., hi] * frac


def robust_time_stats(x: np.ndarray) -> np.ndarray:
    """Mean, log std, skewness, log kurtosis, standardised quantiles, roughness, crossings.

    Returns
    -------
    ndarray, shape (..., 12)
        ``mean``; ``log_std``; ``skewness``; ``log_kurtosis``; the 5, 25, 50, 75 and 95 %
        quantiles minus the mean over the std; log std of the first difference; log of the mean
        absolute difference over the std; the fraction of samples where ``x`` crosses its mean.
    """
    m = x.mean(axis=-1)
    c = x - m[..., None]
    c2 = c * c
    s = np.sqrt(c2.mean(axis=-1))
    sd = s + _EPS
    z = c * (1.0 / sd)[..., None]
    z2 = z * z  # powers by products: z**3, z**4 take a slow general pow
    q = _quantiles(x)
    d = np.diff(x, axis=-1) if x.shape[-1] > 1 else np.zeros_like(x)
    zc = (np.diff(np.signbit(z), axis=-1) != 0).mean(axis=-1) if x.shape[-1] > 1 else 0 * m
    return np.concatenate(
        [
            m[..., None],
            np.log(sd)[..., None],
            (z2 * z).mean(axis=-1)[..., None],
            np.log((z2 * z2).mean(axis=-1) + _EPS)[..., None],
            (q - m[..., None]) / sd[..., None],
            np.log(d.std(axis=-1) + _EPS)[..., None],
            (np.log(np.abs(d).mean(axis=-1) + _EPS) - np.log(sd))[..., None],
            np.asarray(zc)[..., None],
        ],
        axis=-1,
    )


@feature_set("multiband", names=MULTIBAND_NAMES)
def multiband(x: np.ndarray, state: FitState | None = None) -> np.ndarray:
    """Log-spaced band powers, spectral shape and robust time statistics per channel.

    ``[log_band_powers(x), spectral_shape(x), robust_time_stats(x)]`` along the last axis,
    computed in one compiled pass per row (:mod:`feeler.features._multiband_fused`); equal to
    those numpy functions to rounding.
    """
    n = np.shape(x)[-1]
    return _multiband_fused.multiband_features(
        x, edges=cached_log_edges(n // 2 + 1, N_LOG_BANDS), quantiles=_QUANTILE_LEVELS
    )


_TRIPLES = {"gyro_norm": ("wx", "wy", "wz"), "accel_norm": ("ax", "ay", "az")}
_WHEELS = ("curL", "curR", "velL", "velR")


def derive_channels(x: np.ndarray, channels: Sequence[str]) -> tuple[np.ndarray, tuple[str, ...]]:
    """``x`` with the derived channels its channel names allow, and all channel names.

    Added when their inputs are present: ``gyro_norm`` = |(wx, wy, wz)| and ``accel_norm`` =
    |(ax, ay, az)| (invariant to how the IMU is mounted and to the robot's heading);
    ``wheel_speed`` = |velL| + |velR|, ``wheel_turn`` = velL - velR, ``wheel_current`` =
    curL + curR and ``wheel_load`` = (|curL| + |curR|) / (wheel_speed + 0.05), the current per
    unit speed (the 0.05 keeps it finite when the robot stands or spins in place).

    Parameters
    ----------
    x : ndarray, shape (n_windows, n_channels, n_samples)
    channels : sequence of str, length n_channels
    """
    extra, names = _derived(x, channels)
    if extra is None:
        return x, tuple(channels)
    return np.concatenate([x, extra], axis=1), (*channels, *names)


def _derived(x: np.ndarray, channels: Sequence[str]) -> tuple[np.ndarray | None, list[str]]:
    """The derived channels alone, ``(n_windows, n_derived, n_samples)`` (``None`` if none)."""
    idx = {c: i for i, c in enumerate(channels)}
    extra, names = [], []
    for name, triple in _TRIPLES.items():
        if all(c in idx for c in triple):
            extra.append(np.sqrt(sum(x[:, idx[c]] ** 2 for c in triple)))
            names.append(name)
    if all(c in idx for c in _WHEELS):
        cl, cr, vl, vr = (x[:, idx[c]] for c in _WHEELS)
        speed = np.abs(vl) + np.abs(vr)
        extra += [speed, vl - vr, cl + cr, (np.abs(cl) + np.abs(cr)) / (speed + 0.05)]
        names += ["wheel_speed", "wheel_turn", "wheel_current", "wheel_load"]
    return (np.stack(extra, axis=1) if extra else None), names


class MultibandFeatures(TransformerMixin, BaseEstimator):
    """Derived channels, then the ``multiband`` features of every channel.

    Parameters
    ----------
    channels : sequence of str, optional
        Channel names of the windows; they decide which derived channels are added (see
        :func:`derive_channels`). Default ``ch0, ch1, ...`` (none derived).
    multiscale : {False, True, "auto"}
        Also compute the 44 :func:`~feeler.features.multiscale.multiscale` features (a
        frame-averaged spectrum, its cepstrum and its fluctuation over frames) of every
        channel, after its 28 ``multiband`` ones. ``"auto"`` adds them when the fitted windows
        have at least :data:`~feeler.features.multiscale.MIN_SAMPLES` (256) samples: kHz
        contact vibration, not a 100 Hz IMU's short windows; ``True`` requires it.

    Attributes
    ----------
    n_channels_ : int
    multiscale_ : bool
        Whether the multiscale block is computed.
    n_samples_ : int
        Window length the transformer was fitted on (with the multiscale block, transform
        requires the same length, as the block's frames depend on it).
    feature_names_out_ : ndarray of str
        ``<channel>__<feature>``.

    Examples
    --------
    >>> X = np.random.default_rng(0).normal(size=(4, 3, 200))
    >>> fx = MultibandFeatures(channels=["ax", "ay", "az"]).fit(X)
    >>> fx.transform(X).shape  # 3 channels + accel_norm, 28 features each
    (4, 112)
    """

    def __init__(
        self, channels: Sequence[str] | None = None, multiscale: bool | str = False
    ) -> None:
        self.channels = channels
        self.multiscale = multiscale

    def _names(self, n_ch: int) -> tuple[str, ...]:
        names = tuple(self.channels) if self.channels is not None else tuple(
            f"ch{i}" for i in range(n_ch)
        )
        if len(names) != n_ch:
            raise DataError(
                f"channels names {len(names)} channel(s) {list(names)}, but the windows have {n_ch}"
            )
        return names

    def fit(self, X, y=None):
        """Remember the channel count and the output names."""
        W = _check_nd(X)
        names = self._names(W.shape[1])
        _, all_names = derive_channels(W[:1], names)
        n = W.shape[2]
        if self.multiscale not in (False, True, "auto"):
            raise ParameterError(
                f"multiscale must be False, True or 'auto', got {self.multiscale!r}")
        if self.multiscale is True and n < MIN_SAMPLES:
            raise ParameterError(
                f"multiscale=True needs windows of at least {MIN_SAMPLES} samples, got {n}; "
                "use multiscale='auto' (left out for short windows) or longer windows")
        self.multiscale_ = bool(self.multiscale) and n >= MIN_SAMPLES
        self.n_channels_, self.n_samples_ = W.shape[1], n
        per_channel = (*MULTIBAND_NAMES, *(f"ms_{f}" for f in MULTISCALE_NAMES)) \
            if self.multiscale_ else MULTIBAND_NAMES
        self.feature_names_out_ = np.array(
            [f"{c}__{f}" for c in all_names for f in per_channel], dtype=object
        )
        return self

    def transform(self, X) -> np.ndarray:
        """Features, shape ``(n_windows, n_derived_channels * (28 or 72))``, channel-major."""
        check_is_fitted(self, "n_channels_")
        W = _check_nd(X)
        if W.shape[1] != self.n_channels_:
            raise DataError(
                f"MultibandFeatures was fitted on {self.n_channels_} channel(s), "
                f"got windows with {W.shape[1]}"
            )
        ms = getattr(self, "multiscale_", False)  # models saved before the block: none
        if ms and W.shape[2] != self.n_samples_:
            raise DataError(
                f"MultibandFeatures was fitted on windows of {self.n_samples_} samples, got "
                f"{W.shape[2]}: the multiscale block's frames depend on the window length"
            )
        # the features of the derived channels apart: the same numbers as multiband() of
        # derive_channels(W), without copying the windows into one array
        extra, _ = _derived(W, self._names(W.shape[1]))
        blocks = [W] if extra is None else [W, extra]
        out = []
        for B in blocks:
            F = multiband(B)  # (n_windows, n_channels, 28)
            if ms:
                F = np.concatenate([F, multiscale_features(B)], axis=-1)
            out.append(F.reshape(len(W), -1))
        return out[0] if len(out) == 1 else np.hstack(out)

    def get_feature_names_out(self, input_features=None) -> np.ndarray:
        check_is_fitted(self, "feature_names_out_")
        return self.feature_names_out_.copy()

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.three_d_array = True
        return tags

