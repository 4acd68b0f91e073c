"""Scoring unsupervised terrain clustering of time-ordered sequences.

Giguère & Dudek (RSS 2008; Autonomous Robots 26, 2009) compare their windowless clustering with
EM on the pooled samples, an HMM and a window-based method. :func:`cluster_sequence` runs one
method of :data:`feeler.models.CLUSTERERS` on a sequence; :func:`compare_methods` runs several on
the same sequence and scores them the same way: accuracy under the best label permutation (a
fraction), the adjusted Rand index, and the wall-clock fit-and-predict time in seconds.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from sklearn.metrics import adjusted_rand_score
from threadpoolctl import threadpool_limits

from feeler._validation import check_choice, check_int
from feeler.errors import DataError
from feeler.evaluation.metrics import best_permutation_accuracy
from feeler.models.clusterers import fit_predict_sequence, make_clusterer
from feeler.models.sequence_clustering import run_lengths

__all__ = ["cluster_sequence", "compare_methods"]

logger = logging.getLogger(__name__)


def cluster_sequence(
    X, *, method: str, k: int = 2, groups=None, seed: int = 0, **params: Any
) -> tuple[np.ndarray, float]:
    """Cluster a time-ordered sequence with one named method.

    Parameters
    ----------
    X : array-like, shape (n_samples, n_features)
        Feature vectors in time order.
    method : str
        A name in :data:`feeler.models.CLUSTERERS`.
    k : int, default=2
        Number of clusters.
    groups : array-like, shape (n_samples,), optional
        Run id of every sample; consecutive equal ids form one run.
    seed : int
        Random state of the method.
    **params
        Keywords of the method's estimator (``window=`` samples for ``window``).

    Returns
    -------
    labels : ndarray of int, shape (n_samples,)
    seconds : float
        Wall-clock time of fit and predict (BLAS limited to one thread).
    """
    k = check_int("k", k, low=1)
    est = make_clusterer(method, k, random_state=int(seed), **params)
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] < max(2, k):
        raise DataError(f"X must have shape (n_samples >= max(2, k), n_features), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise DataError("X holds NaN or infinite values")
    run_lengths(groups, X.shape[0])  # validates the length of groups
    t0 = time.perf_counter()
    with threadpool_limits(limits=1):  # small matrices: one BLAS thread is fastest
        labels = fit_predict_sequence(est, X, groups)
    seconds = time.perf_counter() - t0
    logger.debug("%s: %d samples in %.3f s", method, X.shape[0], seconds)
    return labels, seconds


def compare_methods(
    X,
    z_true,
    *,
    methods: Sequence[str] = ("windowless", "gmm", "kmeans", "hmm", "window"),
    k: int = 2,
    groups=None,
    seed: int = 0,
    params: dict[str, dict[str, Any]] | None = None,
    on_error: str = "raise",
) -> list[dict[str, Any]]:
    """Run several methods on one sequence; one dict per method.

    Each dict holds ``method``, ``k``, ``n_samples``, ``accuracy`` (a fraction, under the best
    label permutation), ``ari`` (adjusted Rand index) and ``seconds``. ``params`` maps a method
    name to its keywords. A method that cannot fit the sequence (a :class:`DataError`, e.g. EM
    whose every start collapses) raises with ``on_error="raise"``; with ``"record"`` its dict
    has ``accuracy`` and ``ari`` None and the message in ``error``, and the others still run.
    """
    check_choice("on_error", on_error, ("raise", "record"))
    z_true = np.asarray(z_true).ravel()
    params = params or {}
    out = []
    for m in methods:
        try:
            labels, secs = cluster_sequence(X, method=m, k=k, groups=groups, seed=seed,
                                            **params.get(m, {}))
        except DataError as exc:
            if on_error == "raise":
                raise
            logger.warning("%s failed on this sequence: %s", m, exc)
            out.append({"method": m, "k": int(k), "n_samples": int(np.shape(X)[0]),
                        "accuracy": None, "ari": None, "seconds": None, "error": str(exc)})
            continue
        out.append(
            {
                "method": m,
                "k": int(k),
                "n_samples": int(len(labels)),
                "accuracy": best_permutation_accuracy(z_true, labels),
                "ari": float(adjusted_rand_score(z_true, labels)),
                "seconds": float(secs),
            }
        )
    return out
