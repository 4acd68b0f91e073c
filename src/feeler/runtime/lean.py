"""One window at a time, as it runs live: a fitted model reduced to its arithmetic.

A classifier worker scores one window every period (CrunchBot: 200 samples every 100 ms). Most
of a scikit-learn call on one window is input validation, not arithmetic (``FeatureExtractor.
transform`` alone takes about 136 µs on one window). :func:`compile_window_scorer` reads the
fitted parameters of a model once and returns ``score(window) -> (n_classes,)``:

- :class:`~feeler.models.StationaryNaiveBayes` (alone or as the last step of a one-step
  pipeline): one compiled pass over the samples summing ``log P(bin(x) | T)`` — the window's
  log-likelihood of every class, exactly ``predict_log_likelihood``;
- ``FeatureExtractor → [StandardScaler | PCA]* → MLPClassifier`` (``make_model("mlp")``):
  :func:`feeler.models.compile_proba` (the compiled paper-8 features and the forward pass from
  the fitted parameters) on the one window, returning the **log posterior** ``log p(T | x)``
  (flat priors: the log-likelihood up to a constant the same for every class), floored at
  ``log 1e-300``;
- the feeler model, ``MultibandFeatures → GuardedVote`` (``make_model("feeler")``):
  :func:`feeler.models.fastpath_vote.compile_vote_proba` (the features, the boosted trees
  walked in one compiled loop, the logistic regression, the mean), as log posteriors floored
  at ``log 1e-300``;
- anything else through scikit-learn (slower): ``predict_log_likelihood``, else
  ``log(predict_proba)`` floored at 1e-300 (finite, for JSON), else ``predict_log_proba``.

The scorer does not check the window (shape, finiteness): the ring hands it windows of the
model's shape, and the worker checks :func:`check_window_shape` once.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
from sklearn.pipeline import Pipeline

from feeler._numba import compiled
from feeler.errors import ParameterError
from feeler.models import StationaryNaiveBayes, compile_proba
from feeler.models.fastpath_vote import compile_vote_proba

__all__ = ["compile_window_scorer"]

logger = logging.getLogger(__name__)

Scorer = Callable[[np.ndarray], np.ndarray]


@compiled
def _nb_loglik(x, low, inv_width, n_bins, table, diffs, out):  # pragma: no cover - compiled
    n_ch, n = x.shape
    n_cls = table.shape[2]
    for k in range(n_cls):
        out[k] = 0.0
    top = n_bins - 1
    for c in range(n_ch):
        start = 1 if diffs else 0  # with differences the raw channels drop sample 0 as well
        for t in range(start, n):
            b = int(np.floor((x[c, t] - low[c]) * inv_width[c]))
            b = min(max(b, 0), top)
            for k in range(n_cls):
                out[k] += table[c, b, k]
        if diffs:
            h = c + n_ch
            for t in range(1, n):
                b = int(np.floor((x[c, t] - x[c, t - 1] - low[h]) * inv_width[h]))
                b = min(max(b, 0), top)
                for k in range(n_cls):
                    out[k] += table[h, b, k]


def _naive_bayes(nb: StationaryNaiveBayes) -> Scorer:
    table = np.ascontiguousarray(nb.log_table_)
    low = np.ascontiguousarray(nb.bin_low_, dtype=np.float64)
    inv = 1.0 / np.ascontiguousarray(nb.bin_width_, dtype=np.float64)
    n_bins, diffs = table.shape[1], bool(nb.use_differences)

    def score(window: np.ndarray) -> np.ndarray:
        out = np.empty(table.shape[2])
        _nb_loglik(window, low, inv, n_bins, table, diffs, out)
        return out

    return score


def _log_posterior(proba) -> Scorer | None:
    """A compiled ``proba(windows)`` as a scorer of one window: log posteriors floored at
    1e-300 (``None`` if there is no compiled path)."""
    if proba is None:
        return None
    return lambda window: np.log(np.maximum(proba(window[np.newaxis])[0], 1e-300))


def _sklearn(estimator) -> Scorer:
    if hasattr(estimator, "predict_log_likelihood"):
        return lambda w: estimator.predict_log_likelihood(w[np.newaxis])[0]
    if hasattr(estimator, "predict_proba"):  # floored: a forest's zero would give -inf
        return lambda w: np.log(np.maximum(estimator.predict_proba(w[np.newaxis])[0], 1e-300))
    if hasattr(estimator, "predict_log_proba"):
        return lambda w: estimator.predict_log_proba(w[np.newaxis])[0]
    raise ParameterError(
        f"model {type(estimator).__name__} has no predict_log_likelihood, predict_proba "
        "or predict_log_proba; a worker cannot score windows with it")


def compile_window_scorer(estimator) -> tuple[Scorer, str]:
    """``(score, kind)``: ``score(window (n_channels, n_samples)) -> (n_classes,)`` log scores.

    ``kind`` is ``"naive-bayes"`` (log-likelihoods), ``"mlp"`` or ``"feeler"`` (log
    posteriors) or ``"sklearn"`` (the estimator's own log scores, through its checks). Class order is that of
    the estimator's ``classes_``.
    """
    steps = [s for _, s in estimator.steps] if isinstance(estimator, Pipeline) else [estimator]
    if len(steps) == 1 and isinstance(steps[0], StationaryNaiveBayes):
        return _naive_bayes(steps[0]), "naive-bayes"
    scorer = _log_posterior(compile_proba(estimator))
    if scorer is not None:
        return scorer, "mlp"
    scorer = _log_posterior(compile_vote_proba(estimator))
    if scorer is not None:
        return scorer, "feeler"
    logger.info("no lean path for %s; scoring through scikit-learn", type(estimator).__name__)
    return _sklearn(estimator), "sklearn"
