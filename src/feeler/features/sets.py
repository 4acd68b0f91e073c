"""Named feature sets, filled into :data:`FEATURE_SETS` by the :func:`feature_set` decorator.

A feature set maps windows ``(n_windows, n_channels, n_samples)`` plus the state learned in
:meth:`FeatureExtractor.fit` to features ``(n_windows, n_channels, n_features)``. Add your own:

>>> import numpy as np
>>> @feature_set("peak_demo", names=("peak",))
... def _peak(x, state):
...     return np.abs(x).max(axis=-1)[..., np.newaxis]
>>> FEATURE_SETS.get("peak_demo").names
('peak',)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from feeler._registry import Registry
from feeler.features import _fused, spectral

__all__ = ["FEATURE_SETS", "FeatureSet", "FitState", "feature_set"]


@dataclass(frozen=True)
class FitState:
    """What a feature set may use from the training data.

    Attributes
    ----------
    thresholds : ndarray, shape (n_channels, n_thresholds)
        Crossing levels per channel (feature 6 of the paper), uniformly spaced.
    """

    thresholds: np.ndarray


@dataclass(frozen=True)
class FeatureSet:
    """A named set of features: the names and the function computing them."""

    name: str
    names: tuple[str, ...]
    compute: Callable[[np.ndarray, FitState], np.ndarray]
    description: str = ""


FEATURE_SETS: Registry[FeatureSet] = Registry("feature set")


def feature_set(name: str, *, names: tuple[str, ...], description: str = "") -> Callable:
    """Register ``compute(x, state) -> (n_windows, n_channels, len(names))`` as a feature set."""

    def decorator(fn: Callable[[np.ndarray, FitState], np.ndarray]) -> Callable:
        FEATURE_SETS.add(name, FeatureSet(name, names, fn, description or (fn.__doc__ or "")))
        return fn

    return decorator


PAPER8_NAMES = (
    "mean",
    "variance",
    "skewness",
    "kurtosis",
    "moment5",
    "crossings",
    "total_variation",
    "upper_spectrum",
)


def _uniform_levels(state: FitState) -> tuple[np.ndarray, np.ndarray, int]:
    """``low``, ``step`` (per channel) and the count of the uniform crossing levels."""
    th = state.thresholds
    n = th.shape[1]
    step = (th[:, -1] - th[:, 0]) / (n - 1) if n > 1 else np.ones(len(th))
    return th[:, 0], step, n


@feature_set("paper8", names=PAPER8_NAMES)
def _paper8(x: np.ndarray, state: FitState) -> np.ndarray:
    """The eight features of Giguère & Dudek (ICRA 2009)."""
    low, step, n = _uniform_levels(state)
    return _fused.paper8_features(x, low=low, step=step, n_levels=n)


N_BANDS = 8
_QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
SPECTRAL_NAMES = (
    "rms",
    "diff_std",
    *(f"q{int(q * 100):02d}" for q in _QUANTILES),
    "spectral_centroid",
    "spectral_flatness",
    *(f"band{b}" for b in range(N_BANDS)),
)


@feature_set("spectral", names=SPECTRAL_NAMES)
def _spectral(x: np.ndarray, state: FitState) -> np.ndarray:
    """Band log-powers, quantiles, roughness and spectral shape (feeler's own set)."""
    return np.concatenate(
        [
            spectral.rms(x)[..., None],
            spectral.diff_std(x)[..., None],
            spectral.quantiles(x, q=_QUANTILES),
            spectral.spectral_centroid(x)[..., None],
            spectral.spectral_flatness(x)[..., None],
            spectral.band_log_power(x, n_bands=N_BANDS),
        ],
        axis=-1,
    )


@feature_set("rich", names=PAPER8_NAMES + SPECTRAL_NAMES)
def _rich(x: np.ndarray, state: FitState) -> np.ndarray:
    """The paper's eight plus the spectral set: feeler's recommended default beyond the paper."""
    return np.concatenate([_paper8(x, state), _spectral(x, state)], axis=-1)
