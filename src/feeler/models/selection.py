"""Feature selection for the models: the ``k`` columns with the largest ANOVA F statistic.

:class:`TopFeatures` is scikit-learn's ``SelectKBest(f_classif)`` with two differences that a
model with a fixed ``k`` and any number of channels needs: with ``k`` or fewer columns it keeps
them all, silently (a one-channel rod and a sixteen-channel robot share one ``k``), and columns
whose F is undefined (constant in every class) rank last rather than raising warnings.
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin, f_classif
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler._validation import check_int

__all__ = ["TopFeatures"]


class TopFeatures(SelectorMixin, BaseEstimator):
    """Keep the ``k`` features with the largest one-way ANOVA F between the classes.

    Parameters
    ----------
    k : int
        Features kept; all of them when there are ``k`` or fewer.

    Attributes
    ----------
    scores_ : ndarray, shape (n_features,)
        F statistic of each feature (``-inf`` where undefined: a feature constant within every
        class).
    support_ : ndarray of bool, shape (n_features,)
        The kept features; ties in F keep the earlier column.
    n_features_in_ : int

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> y = np.repeat([0, 1], 20)
    >>> X = np.c_[rng.normal(size=40), y + rng.normal(0, 0.1, 40), rng.normal(size=40)]
    >>> TopFeatures(k=1).fit(X, y).get_support().tolist()
    [False, True, False]
    """

    def __init__(self, k: int = 10) -> None:
        self.k = k

    def fit(self, X, y):
        """Rank the features by their F statistic on ``(X, y)``."""
        k = check_int("k", self.k, low=1)
        X, y = validate_data(self, X, y)
        with warnings.catch_warnings(), np.errstate(divide="ignore", invalid="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # constant features: 0/0
            warnings.simplefilter("ignore", UserWarning)  # sklearn's "constant features"
            F, _ = f_classif(X, y)
        self.scores_ = np.where(np.isfinite(F), F, -np.inf)
        support = np.ones(X.shape[1], dtype=bool)
        if X.shape[1] > k:
            support[:] = False
            support[np.argsort(-self.scores_, kind="stable")[:k]] = True
        self.support_ = support
        return self

    def _get_support_mask(self) -> np.ndarray:
        check_is_fitted(self, "support_")
        return self.support_

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.required = True
        return tags
