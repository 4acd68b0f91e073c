"""The feeler model's ``predict_proba`` on one window as plain arithmetic.

A live worker scores one window every period. Through scikit-learn, most of that call on the
feeler model is per-call machinery — input checks at every step, the boosted trees' thread
pool — not arithmetic. :func:`compile_vote_proba` reads the fitted parameters of a
``MultibandFeatures → GuardedVote(trees, linear)`` pipeline (what ``make_model("feeler")``
builds) once and returns the same computation as a function of the windows:

- the features through :class:`~feeler.features.MultibandFeatures` itself (its compiled
  ``multiband`` and ``multiscale`` passes, bit for bit their numpy references);
- the trees: every fitted tree of the :class:`~sklearn.ensemble.HistGradientBoostingClassifier`
  flattened into arrays and walked in one compiled loop (go left when the feature is at most
  the node's threshold, or is missing and missing values go left), summed from the baseline,
  then the softmax (the logistic for two classes);
- the logistic regression: selection, standardisation, the cast to float32, ``x W + b`` and
  the softmax (the logistic for two classes);
- the mean of the members that vote.

The probabilities agree with ``predict_proba`` to rounding (held to it in the tests and in
``benchmarks/runtime.py``). :func:`compile_vote_proba` returns ``None`` for any other
estimator.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.special import expit
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler

from feeler._numba import compiled
from feeler.features import MultibandFeatures
from feeler.features.stack import FeatureStack
from feeler.models.selection import TopFeatures
from feeler.models.vote import GuardedVote

__all__ = ["compile_vote_proba"]

Proba = Callable[[np.ndarray], np.ndarray]


@compiled
def _boost_raw(F, feature, threshold, left, right, leaf, value, missing_left, roots,
               baseline, out):  # pragma: no cover - compiled
    n, n_trees = F.shape[0], roots.shape[1]
    for i in range(n):
        for k in range(n_trees):
            out[i, k] = baseline[k]
        for it in range(roots.shape[0]):
            for k in range(n_trees):
                node = roots[it, k]
                while not leaf[node]:
                    v = F[i, feature[node]]
                    if np.isnan(v):
                        node = left[node] if missing_left[node] else right[node]
                    elif v <= threshold[node]:
                        node = left[node]
                    else:
                        node = right[node]
                out[i, k] += value[node]


def _probabilities(raw: np.ndarray) -> np.ndarray:
    """Class probabilities from raw scores: the logistic of one column, else the softmax.

    The softmax is ``scipy.special.softmax``'s arithmetic (exp of the scores less their
    maximum, over its sum) by numpy's ufuncs directly: on one window scipy's array-namespace
    dispatch costs more than the arithmetic.
    """
    if raw.shape[1] == 1:
        p = expit(raw[:, 0])
        return np.stack([1.0 - p, p], axis=1)
    e = np.exp(raw - np.maximum.reduce(raw, axis=1, keepdims=True))
    return e / np.add.reduce(e, axis=1, keepdims=True)


def _trees(member) -> Proba | None:
    steps = [s for _, s in member.steps] if isinstance(member, Pipeline) else [member]
    if not (len(steps) == 2 and isinstance(steps[0], TopFeatures)
            and isinstance(steps[1], HistGradientBoostingClassifier)):
        return None
    idx = np.flatnonzero(steps[0].get_support())
    hgb = steps[1]
    if getattr(hgb, "is_categorical_", None) is not None and np.any(hgb.is_categorical_):
        return None
    offsets, parts = [], []
    start = 0
    for predictors in hgb._predictors:
        row = []
        for pred in predictors:
            row.append(start)
            parts.append(pred.nodes)
            start += len(pred.nodes)
        offsets.append(row)
    nodes = np.concatenate(parts)
    shift = np.repeat([o for row in offsets for o in row], [len(p) for p in parts])
    arrays = (
        np.ascontiguousarray(nodes["feature_idx"], dtype=np.int64),
        np.ascontiguousarray(nodes["num_threshold"], dtype=np.float64),
        np.ascontiguousarray(nodes["left"].astype(np.int64) + shift),
        np.ascontiguousarray(nodes["right"].astype(np.int64) + shift),
        np.ascontiguousarray(nodes["is_leaf"].astype(np.bool_)),
        np.ascontiguousarray(nodes["value"], dtype=np.float64),
        np.ascontiguousarray(nodes["missing_go_to_left"].astype(np.bool_)),
        np.ascontiguousarray(offsets, dtype=np.int64),
        np.ascontiguousarray(np.ravel(hgb._baseline_prediction), dtype=np.float64),
    )
    n_out = arrays[-2].shape[1]

    def proba(F: np.ndarray) -> np.ndarray:
        raw = np.empty((len(F), n_out))
        _boost_raw(np.ascontiguousarray(F[:, idx]), *arrays, raw)
        return _probabilities(raw)

    return proba


def _linear(member) -> Proba | None:
    steps = [s for _, s in member.steps] if isinstance(member, Pipeline) else [member]
    if not (len(steps) == 4 and isinstance(steps[0], TopFeatures)
            and isinstance(steps[1], StandardScaler)
            and isinstance(steps[2], FunctionTransformer)
            and isinstance(steps[3], LogisticRegression)):
        return None
    idx = np.flatnonzero(steps[0].get_support())
    sc, lr = steps[1], steps[3]
    mean = sc.mean_ if sc.with_mean else np.zeros(len(idx))
    scale = sc.scale_ if sc.with_std else np.ones(len(idx))
    cast = steps[2].func
    W, b = np.ascontiguousarray(lr.coef_.T), np.asarray(lr.intercept_)

    def proba(F: np.ndarray) -> np.ndarray:
        # in the cast's dtype, as scikit-learn computes x W + b on the float32 features
        return _probabilities(np.asarray(cast((F[:, idx] - mean) / scale)) @ W + b)

    return proba


def compile_vote_proba(estimator) -> Proba | None:
    """``proba(windows) -> (n, n_classes)`` for a fitted feeler model, else ``None``.

    Parameters
    ----------
    estimator : Pipeline
        ``MultibandFeatures → GuardedVote`` whose voting members are ``TopFeatures →
        HistGradientBoostingClassifier`` and ``TopFeatures → StandardScaler →
        FunctionTransformer → LogisticRegression`` (``make_model("feeler")``, fitted).

    Returns
    -------
    callable or None
        Takes windows ``(n, n_channels, n_samples)``; class order is ``estimator.classes_``.
    """
    if not (isinstance(estimator, Pipeline) and len(estimator.steps) == 2):
        return None
    fx, vote = estimator.steps[0][1], estimator.steps[1][1]
    base = fx.base if isinstance(fx, FeatureStack) else fx
    if not (isinstance(base, MultibandFeatures) and isinstance(vote, GuardedVote)
            and hasattr(vote, "estimators_")):
        return None
    members = []
    for member in vote.estimators_:
        p = _trees(member) or _linear(member)
        if p is None:
            return None
        members.append(p)

    def proba(windows: np.ndarray) -> np.ndarray:
        F = fx.transform(windows)
        P = members[0](F)
        for m in members[1:]:
            P = P + m(F)
        return P / len(members)

    return proba
