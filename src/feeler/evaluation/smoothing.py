"""Causal smoothing of per-window class probabilities along a run: an HMM forward filter.

Terrain persists: a robot drives over one surface for many windows before it changes. The
filter treats the classifier's probabilities divided by the training class priors as scaled
likelihoods (a hybrid HMM) and runs the forward pass with a *sticky* transition: stay with
probability ``1 - switch_rate``, move to each other class with ``switch_rate / (K - 1)``.
Each output uses only the windows up to it, so it runs live exactly as it runs offline: the
filter is :class:`feeler.models.CausalSmoother`, which the live classifier worker runs too.
"""

from __future__ import annotations

import numpy as np

from feeler.errors import DataError
from feeler.models.smoothing import CausalSmoother

__all__ = ["causal_filter", "learn_switch_rate", "switch_latency"]



def learn_switch_rate(y: np.ndarray, groups: np.ndarray, start_s: np.ndarray) -> float:
    """Terrain changes per window in labelled runs: (changes + runs) / windows.

    Each run counts one change at its start (a run is a drive that may begin on any terrain),
    so runs of one label still give a rate above 0: one change every mean run length.

    Parameters
    ----------
    y, groups, start_s : ndarray, shape (n_windows,)
        Labels, run ids and window starts (s) of the training windows.
    """
    y, groups, start_s = np.asarray(y), np.asarray(groups), np.asarray(start_s, dtype=float)
    if len(y) == 0:
        raise DataError("cannot learn a switch rate from no windows")
    changes = 0
    runs = np.unique(groups)
    for r in runs:
        m = np.flatnonzero(groups == r)
        lab = y[m[np.argsort(start_s[m], kind="stable")]]
        changes += int(np.sum(lab[1:] != lab[:-1]))
    return float(min(0.5, (changes + len(runs)) / len(y)))


def causal_filter(
    proba: np.ndarray, switch_rate: float, *, prior: np.ndarray | None = None
) -> np.ndarray:
    """Forward-filtered class probabilities of one sequence of windows.

    Parameters
    ----------
    proba : ndarray, shape (n_windows, n_classes)
        A classifier's per-window probabilities, in time order.
    switch_rate : float in (0, 1)
        Probability of a change of terrain between two consecutive windows.
    prior : ndarray, shape (n_classes,), optional
        Class frequencies of the training data, divided out of ``proba``; default uniform.

    Returns
    -------
    ndarray, shape (n_windows, n_classes)
        ``p(class at t | windows 0..t)``; rows sum to 1.

    Examples
    --------
    >>> p = np.array([[0.9, 0.1], [0.4, 0.6], [0.9, 0.1]])
    >>> causal_filter(p, 0.05).argmax(axis=1).tolist()  # the lone doubt is smoothed over
    [0, 0, 0]
    """
    P = np.asarray(proba, dtype=float)
    if P.ndim != 2 or P.shape[1] < 2:
        raise DataError(f"proba must have shape (n_windows, n_classes >= 2), got {P.shape}")
    smoother = CausalSmoother(P.shape[1], switch_rate, prior=prior)
    out = np.empty_like(P)
    for t in range(len(P)):
        out[t] = smoother.update(P[t])
    return out


def switch_latency(pred: np.ndarray, y: np.ndarray) -> tuple[float, int, int]:
    """Mean windows from each true change until ``pred`` first names the new label.

    Parameters
    ----------
    pred, y : ndarray, shape (n_windows,)
        Predicted and true labels of one sequence, in time order.

    Returns
    -------
    mean_windows : float
        Mean, over the changes detected before the next change, of the windows between the
        change and the first window predicted as the new label (0: detected at once). NaN when
        none was detected.
    n_changes : int
    n_missed : int
        Changes whose new label was never predicted before the next change (or the end).
    """
    pred, y = np.asarray(pred), np.asarray(y)
    cuts = np.flatnonzero(y[1:] != y[:-1]) + 1
    ends = np.append(cuts[1:], len(y))
    lat, missed = [], 0
    for c, e in zip(cuts, ends, strict=True):
        hit = np.flatnonzero(pred[c:e] == y[c])
        if len(hit):
            lat.append(int(hit[0]))
        else:
            missed += 1
    return (float(np.mean(lat)) if lat else float("nan")), len(cuts), missed
