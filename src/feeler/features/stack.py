"""Two feature transformers of the same windows side by side, the second only for long windows.

:class:`FeatureStack` is how ``--model feeler`` adds the
:class:`~feeler.features.dilated.DilatedKernelFeatures` block to the
:class:`~feeler.features.MultibandFeatures`: the block's kernels resolve a kHz contact
vibration's texture, while a 100 Hz IMU's short windows are left to the band features alone.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, TransformerMixin, clone
from sklearn.utils.validation import check_is_fitted

from feeler._validation import check_int
from feeler.features.extractor import _check_nd

__all__ = ["FeatureStack"]


class FeatureStack(TransformerMixin, BaseEstimator):
    """``base``'s features, then ``extra``'s for windows of ``min_samples`` samples or more.

    Parameters
    ----------
    base : transformer
        Fitted on every window set; its features come first.
    extra : transformer
        Fitted (a clone) only when the training windows have at least ``min_samples``
        samples; its features follow ``base``'s.
    min_samples : int >= 0
        Shortest windows that get the ``extra`` block (0: always).

    Attributes
    ----------
    base_, extra_ : fitted transformers (``extra_`` is ``None`` below ``min_samples``)
    n_base_, n_extra_ : int
        Feature counts of the two blocks.

    Examples
    --------
    >>> from feeler.features import MultibandFeatures
    >>> from feeler.features.dilated import DilatedKernelFeatures
    >>> X = np.random.default_rng(0).normal(size=(8, 1, 300))
    >>> fs = FeatureStack(MultibandFeatures(), DilatedKernelFeatures(n_kernels=2, diff=False,
    ...                   random_state=0), min_samples=256).fit(X)
    >>> fs.n_base_, fs.n_extra_
    (28, 42)
    >>> FeatureStack(MultibandFeatures(), DilatedKernelFeatures(), min_samples=256).fit(
    ...     X[..., :200]).extra_ is None
    True
    """

    def __init__(self, base, extra, *, min_samples: int = 0) -> None:
        self.base = base
        self.extra = extra
        self.min_samples = min_samples

    def fit(self, X, y=None):
        """Fit ``base``, and ``extra`` when the windows are long enough."""
        W = _check_nd(X)
        low = check_int("min_samples", self.min_samples, low=0)
        self.base_ = clone(self.base).fit(W, y)
        self.n_base_ = self.base_.transform(W[:1]).shape[1]
        self.extra_ = clone(self.extra).fit(W, y) if W.shape[2] >= low else None
        self.n_extra_ = 0 if self.extra_ is None else self.extra_.transform(W[:1]).shape[1]
        return self

    def transform(self, X) -> np.ndarray:
        """Features, shape ``(n_windows, n_base_ + n_extra_)``."""
        check_is_fitted(self, "base_")
        W = _check_nd(X)
        F = self.base_.transform(W)
        return F if self.extra_ is None else np.hstack([F, self.extra_.transform(W)])

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.three_d_array = True
        return tags
