"""Compression of heavy-tailed window features before they are standardised.

The rod's window features (:mod:`feeler.features`, ``paper8``) are moments and counts whose
spread across windows is skewed and heavy-tailed: a fourth or fifth moment of a 0.25 s window
over a tile joint is tens of times its typical value. Standardised as they are, a few such
windows set each feature's scale and the directions of largest variance (what PCA keeps) are
the outliers, not the terrains. :class:`SignedLogScaler` compresses each feature by a signed
logarithm in units of its typical magnitude first, so a feature's scale is set by the bulk of
its windows.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.utils.validation import check_is_fitted, validate_data

__all__ = ["SignedLogScaler", "signed_log"]


def signed_log(X: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``sign(x) · log(1 + |x| / s)`` per feature (``s`` > 0, shape (n_features,)).

    Linear near zero (``x / s`` for ``|x| ≪ s``), logarithmic in the tails; odd, so a signed
    feature (skewness) keeps its sign.

    >>> signed_log(np.array([[-3.0, 0.0, 3.0]]), np.ones(3)).round(4).tolist()
    [[-1.3863, 0.0, 1.3863]]
    """
    return np.sign(X) * np.log1p(np.abs(X) / scale)


class SignedLogScaler(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """Signed-log compression of every feature in units of its median magnitude.

    ``fit`` stores ``scale_[j] = median_t |X[t, j]|`` (1 where that is 0 or not finite);
    ``transform`` returns :func:`signed_log` ``(X, scale_)``. Follow it with a
    :class:`~sklearn.preprocessing.StandardScaler`.

    Attributes
    ----------
    scale_ : ndarray, shape (n_features,)
        Median absolute value of each feature in the fitted data, units of ``X``.
    n_features_in_ : int

    Examples
    --------
    >>> X = np.array([[1.0], [2.0], [100.0]])
    >>> SignedLogScaler().fit_transform(X).round(3).ravel().tolist()
    [0.405, 0.693, 3.932]
    """

    def fit(self, X, y=None):
        """Store the median magnitude of every feature of ``X`` (n_samples, n_features)."""
        X = validate_data(self, X, dtype=np.float64)
        scale = np.median(np.abs(X), axis=0)
        self.scale_ = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
        return self

    def transform(self, X):
        """The compressed features, shape (n_samples, n_features)."""
        check_is_fitted(self, "scale_")
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return signed_log(X, self.scale_)
