"""A soft vote whose members must each beat a trivial model on their own training windows.

A boosted-tree ensemble can diverge: with no L2 penalty on its Newton leaf values, a class of
a few windows whose predicted probability has gone to zero gives a leaf a near-zero hessian
and an enormous value, and after a few rounds the raw scores are in the thousands and the
model predicts one class for nearly everything — its training accuracy falls to chance,
depending only on its ``random_state``. Nothing in the vote would notice: the other member
would be outvoted on the windows where the broken one is confidently wrong.

:class:`GuardedVote` checks every member after its fit. A member is *trivial* when its
training accuracy is no better than always predicting the majority class, or its training
log-loss is no better than that of the class frequencies (a confidently wrong model can pass
the first test but not the second). A trivial member is refitted once with its ``safer``
parameters; if it is still trivial it is dropped from the vote. Both are announced with a
:class:`~feeler.errors.FitWarning` and counted in ``members_refit_`` and ``members_dropped_``
(``feeler evaluate`` reports them per split). If every member is trivial the fit fails with a
:class:`~feeler.errors.DataError` rather than return a model no better than a constant.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from sklearn.base import ClassifierMixin, clone
from sklearn.preprocessing import LabelEncoder
from sklearn.utils.metaestimators import _BaseComposition
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler.errors import DataError, FitWarning, ParameterError

__all__ = ["GuardedVote", "is_trivial_fit"]


def is_trivial_fit(proba: np.ndarray, y: np.ndarray) -> bool:
    """Whether class probabilities ``proba`` fit labels ``y`` no better than a constant.

    Parameters
    ----------
    proba : ndarray, shape (n_windows, n_classes)
        A fitted model's probabilities on its own training windows.
    y : ndarray of int, shape (n_windows,)
        Class indices ``0 .. n_classes - 1``.

    Returns
    -------
    bool
        True when the accuracy of ``argmax(proba)`` is at most the majority class's share, or
        the mean log-loss is at least that of predicting the class frequencies
        (``-sum(p_c log p_c)``, the labels' entropy).

    Examples
    --------
    >>> y = np.array([0, 0, 1, 1])
    >>> is_trivial_fit(np.array([[.9, .1], [.8, .2], [.2, .8], [.1, .9]]), y)
    False
    >>> is_trivial_fit(np.full((4, 2), 0.5), y)
    True
    """
    proba = np.asarray(proba, dtype=float)
    y = np.asarray(y)
    freq = np.bincount(y, minlength=proba.shape[1]) / len(y)
    accuracy = float(np.mean(np.argmax(proba, axis=1) == y))
    p_true = np.clip(proba[np.arange(len(y)), y], 1e-15, 1.0)
    log_loss = float(-np.mean(np.log(p_true)))
    nz = freq[freq > 0]
    entropy = float(-np.sum(nz * np.log(nz)))
    return accuracy <= float(freq.max()) + 1e-12 or log_loss >= entropy - 1e-12


class GuardedVote(ClassifierMixin, _BaseComposition):
    """Soft vote (mean class probability) of members that each beat a trivial fit.

    Parameters
    ----------
    estimators : list of (str, estimator)
        Named members, each with ``predict_proba``; their parameters are this estimator's
        as ``<name>__<param>``.
    safer : mapping of str to dict, optional
        For a member name, the parameters (``set_params`` keys) of its one refit when its
        first fit is trivial (see :func:`is_trivial_fit`). A member without an entry is
        dropped at once.

    Attributes
    ----------
    classes_ : ndarray
    estimators_ : list of estimator
        The fitted members that vote.
    named_estimators_ : dict
        ``name -> fitted member`` for the members that vote.
    members_refit_ : list of str
        Members whose first fit was trivial and that were refitted with ``safer`` settings.
    members_dropped_ : list of str
        Members still trivial after the refit (or without ``safer`` settings), left out of
        the vote.
    """

    def __init__(
        self,
        estimators: Sequence[tuple[str, Any]],
        *,
        safer: Mapping[str, Mapping[str, Any]] | None = None,
    ) -> None:
        self.estimators = estimators
        self.safer = safer

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Parameters, with every member's as ``<name>__<param>`` (as scikit-learn's
        :class:`~sklearn.ensemble.VotingClassifier`), so ``random_state`` reaches the trees."""
        return self._get_params("estimators", deep=deep)

    def set_params(self, **params: Any) -> GuardedVote:
        """Set parameters, a member's as ``<name>__<param>``."""
        self._set_params("estimators", **params)
        return self

    def _check_members(self) -> list[tuple[str, Any]]:
        members = list(self.estimators)
        names = [n for n, _ in members]
        if not members or len(set(names)) != len(names):
            raise ParameterError(
                f"estimators must be a non-empty list of uniquely named members, got {names}"
            )
        unknown = sorted(set(self.safer or {}) - set(names))
        if unknown:
            raise ParameterError(f"safer names members that are not in the vote: {unknown}")
        return members

    def fit(self, X, y):
        """Fit every member on ``(X, y)``; refit or drop the trivial ones."""
        members = self._check_members()
        X, y = validate_data(self, X, y)
        check_classification_targets(y)
        le = LabelEncoder().fit(y)
        if len(le.classes_) < 2:
            raise DataError(
                "a classifier needs windows of at least 2 classes, got 1 class: "
                f"{le.classes_.tolist()}"
            )
        yi = le.transform(y)
        self.classes_ = le.classes_
        fitted, refit, dropped = {}, [], []
        for name, est in members:
            model = clone(est).fit(X, yi)
            if is_trivial_fit(model.predict_proba(X), yi):
                params = (self.safer or {}).get(name)
                if params is not None:
                    refit.append(name)
                    warnings.warn(
                        f"vote member {name!r} fitted its {len(yi)} training windows no better "
                        f"than a constant; refitting it with {dict(params)}", FitWarning,
                        stacklevel=2)
                    model = clone(est).set_params(**params).fit(X, yi)
                if params is None or is_trivial_fit(model.predict_proba(X), yi):
                    dropped.append(name)
                    warnings.warn(
                        f"vote member {name!r} still fits its training windows no better than "
                        "a constant; it is left out of the vote", FitWarning, stacklevel=2)
                    continue
            fitted[name] = model
        if not fitted:
            raise DataError(
                f"no member of the vote ({', '.join(n for n, _ in members)}) fits its "
                f"{len(yi)} training windows of {len(le.classes_)} classes better than always "
                "predicting the most frequent class: the features do not tell these classes apart"
            )
        self.named_estimators_ = fitted
        self.estimators_ = list(fitted.values())
        self.members_refit_, self.members_dropped_ = refit, dropped
        return self

    def predict_proba(self, X) -> np.ndarray:
        """Mean of the voting members' class probabilities, shape ``(n, n_classes)``."""
        check_is_fitted(self, "estimators_")
        X = validate_data(self, X, reset=False)
        P = self.estimators_[0].predict_proba(X)
        for est in self.estimators_[1:]:
            P = P + est.predict_proba(X)
        return P / len(self.estimators_)

    def predict(self, X) -> np.ndarray:
        """The class of largest mean probability."""
        proba = self.predict_proba(X)
        return self.classes_[np.argmax(proba, axis=1)]
