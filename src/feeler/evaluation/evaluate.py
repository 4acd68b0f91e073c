"""Repeated train/test evaluation of a model on windows: accuracy, confusion, subsets, PCA sweep."""

from __future__ import annotations

import logging
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from sklearn.base import BaseEstimator, clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import confusion_matrix
from threadpoolctl import threadpool_limits

from feeler._validation import check_real
from feeler.errors import DataError, ParameterError
from feeler.evaluation.parallel import run_tasks
from feeler.evaluation.smoothing import causal_filter, learn_switch_rate, switch_latency
from feeler.evaluation.splits import make_splitter
from feeler.signals import WindowSet

__all__ = ["SMOOTHERS", "EvaluationResult", "PCASweep", "evaluate", "pca_sweep", "seeded"]

SMOOTHERS = ("causal",)

logger = logging.getLogger(__name__)


def seeded(estimator: BaseEstimator, random_state: int) -> BaseEstimator:
    """A clone of ``estimator`` with every ``random_state`` parameter set to ``random_state``."""
    est = clone(estimator)
    keys = [
        k for k in est.get_params(deep=True) if k == "random_state" or k.endswith("__random_state")
    ]
    return est.set_params(**{k: int(random_state) for k in keys})


@dataclass
class EvaluationResult:
    """Accuracy over repeated splits, the pooled confusion matrix and subset accuracies.

    Attributes
    ----------
    protocol : str
        ``paper`` (random split of windows) or ``runs`` (split of runs).
    classes : list of str
    accuracies : ndarray, shape (n_splits,)
        Test accuracy of each split.
    confusion : ndarray, shape (n_classes, n_classes)
        Test counts pooled over splits; rows true, columns predicted, in ``classes`` order.
    train_accuracies : ndarray, shape (n_splits,)
        Accuracy of each split's model on its own training windows (a model that fits them
        no better than chance is broken, not unlucky).
    members_refit, members_dropped : ndarray of int, shape (n_splits,)
        Per split, the members of a :class:`~feeler.models.vote.GuardedVote` (``--model
        feeler``) refitted with safer settings, or left out of the vote, because their first
        fit was no better than a constant; zeros for other models.
    subsets : dict
        ``name -> (n_splits,)`` accuracies on test windows whose true class is in the subset,
        for the model trained on all classes (the paper's outdoor-only row).
    fit_seconds : ndarray, shape (n_splits,)
        Wall time of each split's fit (one process, one BLAS thread), s.
    predict_us_per_window : ndarray, shape (n_splits,)
        Wall time of each split's prediction of its test windows, per window, µs.
    smoothing : dict
        Empty, or (``smooth='causal'``) the smoothed accuracy of each split, kept apart from
        the per-window ``accuracies``, the switch rates used and the switch latencies.
    """

    protocol: str
    window_s: float
    classes: list[str]
    accuracies: np.ndarray
    confusion: np.ndarray
    train_accuracies: np.ndarray
    n_windows: int
    n_runs: int
    subsets: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    fit_seconds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    predict_us_per_window: np.ndarray = field(default_factory=lambda: np.zeros(0))
    smoothing: dict[str, Any] = field(default_factory=dict)
    members_refit: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    members_dropped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def accuracy_mean(self) -> float:
        return float(np.mean(self.accuracies))

    @property
    def accuracy_std(self) -> float:
        return float(np.std(self.accuracies))

    @property
    def worst_split(self) -> int:
        """Index of the split of lowest test accuracy."""
        return int(np.argmin(self.accuracies))

    def _per_split(self, counts: np.ndarray) -> np.ndarray:
        return counts if len(counts) == len(self.accuracies) else np.zeros(
            len(self.accuracies), dtype=int)

    def confusion_percent(self) -> np.ndarray:
        """Confusion matrix with each row in percent of that class's test windows."""
        totals = self.confusion.sum(axis=1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(totals > 0, 100.0 * self.confusion / np.maximum(totals, 1), np.nan)

    def per_class_percent(self) -> dict[str, float]:
        """Success rate of each class in percent (the confusion diagonal)."""
        d = np.diag(self.confusion_percent())
        return {c: float(v) for c, v in zip(self.classes, d, strict=True)}

    def sorted_by_success(self) -> tuple[list[str], np.ndarray]:
        """Classes and percent confusion matrix, rows and columns sorted by success (Fig. 4)."""
        pct = self.confusion_percent()
        order = np.argsort(-np.nan_to_num(np.diag(pct), nan=-1.0), kind="stable")
        return [self.classes[i] for i in order], pct[np.ix_(order, order)]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (the ``feeler evaluate --json`` contract)."""
        pct = self.confusion_percent()
        return {
            "protocol": self.protocol,
            "window_s": self.window_s,
            "accuracy_mean": self.accuracy_mean,
            "accuracy_std": self.accuracy_std,
            "accuracies": self.accuracies.tolist(),
            "accuracy_worst": float(np.min(self.accuracies)),
            "train_accuracy_mean": float(np.mean(self.train_accuracies)),
            "train_accuracy_min": float(np.min(self.train_accuracies)),
            "train_accuracies": self.train_accuracies.tolist(),
            "split_accuracies": [
                {"split": i, "test": float(te), "train": float(tr),
                 "members_refit": int(rf), "members_dropped": int(dr)}
                for i, (te, tr, rf, dr) in enumerate(zip(
                    self.accuracies, self.train_accuracies, self._per_split(self.members_refit),
                    self._per_split(self.members_dropped), strict=True))
            ],
            "members_refit": int(np.sum(self.members_refit)),
            "members_dropped": int(np.sum(self.members_dropped)),
            "classes": list(self.classes),
            "confusion_percent": np.round(np.nan_to_num(pct, nan=0.0), 4).tolist(),
            "confusion_counts": self.confusion.astype(int).tolist(),
            "per_class_percent": self.per_class_percent(),
            "subsets": {
                k: {"accuracy_mean": float(np.nanmean(v)), "accuracy_std": float(np.nanstd(v))}
                for k, v in self.subsets.items()
            },
            "n_splits": len(self.accuracies),
            "fit_seconds_mean": _mean_or_none(self.fit_seconds),
            "predict_us_per_window": _mean_or_none(self.predict_us_per_window),
            **({"smoothing": _smoothing_summary(self.smoothing)} if self.smoothing else {}),
            "n_windows": self.n_windows,
            "n_runs": self.n_runs,
            **self.info,
        }


def _mean_or_none(a: np.ndarray) -> float | None:
    return float(np.mean(a)) if len(a) else None


def _nanmean(v) -> float | None:
    a = np.asarray(v, dtype=float)
    return float(np.nanmean(a)) if np.isfinite(a).any() else None


def _smoothing_summary(sm: dict[str, Any]) -> dict[str, Any]:
    acc = np.asarray(sm["accuracies"])
    return {
        "method": sm["method"],
        "smoothed_accuracy_mean": float(acc.mean()),
        "smoothed_accuracy_std": float(acc.std()),
        "smoothed_accuracies": acc.tolist(),
        "switch_rate_mean": float(np.mean(sm["switch_rate"])),
        "switch_rate_learned": sm["learned"],
        "switch_latency_windows": _nanmean(sm["latency"]),
        "switch_latency_windows_unsmoothed": _nanmean(sm["latency_raw"]),
        "switch_changes": int(np.sum(sm["changes"])),
        "switch_missed": int(np.sum(sm["missed"])),
        "switch_missed_unsmoothed": int(np.sum(sm["missed_raw"])),
    }


def _smoothed(
    est, X, y, groups, start_s, train, test, switch_rate: float | None, random_state: int
) -> dict[str, Any]:
    """Causal filtering of the test runs, one by one and concatenated in a seeded order."""
    rate = (
        learn_switch_rate(y[train], groups[train], start_s[train])
        if switch_rate is None
        else float(switch_rate)
    )
    classes = np.asarray(est.classes_)
    prior = np.array([np.mean(y[train] == c) for c in classes])
    with threadpool_limits(limits=1):
        proba = est.predict_proba(X[test])
    runs = {}
    for i, r in enumerate(groups[test]):
        runs.setdefault(r, []).append(i)
    order = {r: np.array(ix)[np.argsort(start_s[test][ix], kind="stable")] for r, ix in runs.items()}
    correct = np.zeros(len(test), dtype=bool)
    for ix in order.values():
        sm = classes[causal_filter(proba[ix], rate, prior=prior).argmax(axis=1)]
        correct[ix] = sm == y[test][ix]
    names = sorted(order)
    perm = np.random.default_rng(random_state).permutation(len(names))
    seq = np.concatenate([order[names[j]] for j in perm])
    truth = y[test][seq]
    raw = classes[proba[seq].argmax(axis=1)]
    smooth = classes[causal_filter(proba[seq], rate, prior=prior).argmax(axis=1)]
    lat, n_changes, missed = switch_latency(smooth, truth)
    lat_raw, _, missed_raw = switch_latency(raw, truth)
    return {
        "accuracy": float(correct.mean()),
        "switch_rate": rate,
        "latency": lat,
        "latency_raw": lat_raw,
        "changes": n_changes,
        "missed": missed,
        "missed_raw": missed_raw,
    }


def _fit_score(
    estimator: BaseEstimator,
    X: np.ndarray,
    y: np.ndarray,
    train: np.ndarray,
    test: np.ndarray,
    random_state: int,
    classes: list[str],
    subsets: Mapping[str, Sequence[str]],
    smooth: dict[str, Any] | None = None,
) -> dict[str, Any]:
    # Parallelism is across splits: a multi-threaded BLAS on these small matrices only spins
    # (an L-BFGS fit of the paper's MLP runs about 15x faster on one BLAS thread).
    with threadpool_limits(limits=1), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        est = seeded(estimator, random_state)
        t0 = time.perf_counter()
        est.fit(X[train], y[train])
        fit_s = time.perf_counter() - t0
    not_converged = any(issubclass(w.category, ConvergenceWarning) for w in caught)
    for w in caught:
        if not issubclass(w.category, ConvergenceWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    with threadpool_limits(limits=1):
        t0 = time.perf_counter()
        pred = est.predict(X[test])
        predict_s = time.perf_counter() - t0
        train_acc = float(np.mean(est.predict(X[train]) == y[train]))
    correct = pred == y[test]
    sub = {}
    for name, members in subsets.items():
        m = np.isin(y[test], list(members))
        sub[name] = float(correct[m].mean()) if m.any() else np.nan
    smoothed = None
    if smooth is not None:
        smoothed = _smoothed(
            est, X, y, smooth["groups"], smooth["start_s"], train, test,
            smooth["switch_rate"], random_state,
        )
    refit, dropped = _guard_counts(est)
    return {
        "smoothed": smoothed,
        "accuracy": float(correct.mean()),
        "train_accuracy": train_acc,
        "members_refit": refit,
        "members_dropped": dropped,
        "confusion": confusion_matrix(y[test], pred, labels=classes),
        "subsets": sub,
        "converged": not not_converged,
        "fit_s": fit_s,
        "predict_us_per_window": 1e6 * predict_s / len(test),
    }


def _guard_counts(est: BaseEstimator) -> tuple[int, int]:
    """Members refitted and dropped by a guarded vote in ``est`` (a pipeline's last step)."""
    last = est.steps[-1][1] if hasattr(est, "steps") else est
    return (len(getattr(last, "members_refit_", ())), len(getattr(last, "members_dropped_", ())))


def _splits(windows: WindowSet, protocol: str, n_splits: int, test_size: float, seed: int):
    splitter = make_splitter(protocol, n_splits=n_splits, test_size=test_size, random_state=seed)
    out = []
    groups = windows.groups if protocol == "runs" else None
    for train, test in splitter.split(windows.X, windows.y, groups):
        if len(test) == 0 or len(np.unique(windows.y[train])) < 2:
            raise DataError(
                f"protocol {protocol!r} produced an unusable split ({len(train)} train, "
                f"{len(test)} test windows); the dataset is too small for it"
            )
        out.append((train, test))
    return out


def _split_seeds(seed: int, n: int) -> list[int]:
    ss = np.random.SeedSequence(seed)
    return [int(s.generate_state(1)[0]) for s in ss.spawn(n)]


def evaluate(
    windows: WindowSet,
    estimator: BaseEstimator,
    *,
    protocol: str = "runs",
    n_splits: int = 25,
    test_size: float = 0.3,
    seed: int = 0,
    subsets: Mapping[str, Sequence[str]] | None = None,
    progress: Callable[[int], None] | None = None,
    smooth: str | None = None,
    switch_rate: float | None = None,
) -> EvaluationResult:
    """Train and test ``estimator`` on ``n_splits`` repeated splits of ``windows``.

    Parameters
    ----------
    windows : WindowSet
    estimator : sklearn estimator
        Unfitted; cloned for every split with its ``random_state`` parameters derived from
        ``seed``. Takes windows ``(n, n_channels, n_samples)``.
    protocol : {'runs', 'paper'}
        ``runs`` splits whole runs (honest, default); ``paper`` splits windows at random as
        Giguère & Dudek (ICRA 2009) did.
    n_splits : int
        Repeats (the paper: 25).
    test_size : float
        Fraction held out (the paper: 0.3).
    seed : int
        Seeds the splits and the models: same seed, same numbers.
    subsets : mapping, optional
        Named class subsets to score separately, e.g. ``{"outdoor": [...]}``.
    progress : callable, optional
        Called with 1 after each split.
    smooth : {None, 'causal'}
        Also score the test runs after causal HMM-forward smoothing of the per-window
        probabilities (:func:`feeler.evaluation.smoothing.causal_filter`), each run filtered
        from its start; and measure the switch latency on the test runs concatenated in a
        seeded order. Reported in ``smoothing``, apart from the per-window accuracy. The
        estimator must have ``predict_proba``.
    switch_rate : float in (0, 1), optional
        Change probability between consecutive windows for the smoother; default learned from
        each split's training runs (:func:`~feeler.evaluation.smoothing.learn_switch_rate`).

    Splits run in parallel through joblib (see :func:`feeler.evaluation.compute_backend`).
    """
    subsets = dict(subsets or {})
    classes = windows.classes
    for name, members in subsets.items():
        unknown = sorted(set(members) - set(classes))
        if unknown:
            raise ParameterError(f"subset {name!r} names classes not in the data: {unknown}")
    sm = _smooth_options(estimator, windows, smooth, switch_rate)
    splits = _splits(windows, protocol, n_splits, test_size, seed)
    seeds = _split_seeds(seed, len(splits))
    tasks = [
        (estimator, windows.X, windows.y, tr, te, s, classes, subsets, sm)
        for (tr, te), s in zip(splits, seeds, strict=True)
    ]
    results = run_tasks(_fit_score, tasks, progress=progress)
    smoothing = {}
    if sm is not None:
        smoothing = {
            "method": smooth,
            "learned": switch_rate is None,
            "accuracies": [r["smoothed"]["accuracy"] for r in results],
            **{k: [r["smoothed"][k] for r in results]
               for k in ("switch_rate", "latency", "latency_raw", "changes", "missed",
                         "missed_raw")},
        }
    unconverged = sum(not r["converged"] for r in results)
    if unconverged:
        logger.info("%d of %d fits stopped at their iteration limit", unconverged, len(results))
    return EvaluationResult(
        protocol=protocol,
        window_s=windows.window_s,
        classes=classes,
        accuracies=np.array([r["accuracy"] for r in results]),
        confusion=np.sum([r["confusion"] for r in results], axis=0),
        train_accuracies=np.array([r["train_accuracy"] for r in results]),
        n_windows=len(windows),
        n_runs=windows.n_runs,
        subsets={k: np.array([r["subsets"][k] for r in results]) for k in subsets},
        info={"fits_not_converged": unconverged},
        fit_seconds=np.array([r["fit_s"] for r in results]),
        predict_us_per_window=np.array([r["predict_us_per_window"] for r in results]),
        smoothing=smoothing,
        members_refit=np.array([r["members_refit"] for r in results], dtype=int),
        members_dropped=np.array([r["members_dropped"] for r in results], dtype=int),
    )


def _smooth_options(estimator, windows: WindowSet, smooth, switch_rate) -> dict | None:
    if smooth is None:
        if switch_rate is not None:
            raise ParameterError("switch_rate applies only with smooth='causal'")
        return None
    if smooth not in SMOOTHERS:
        raise ParameterError(f"smooth must be one of {', '.join(SMOOTHERS)} or None, got {smooth!r}")
    if switch_rate is not None:
        check_real("switch_rate", switch_rate, low=0, high=1, low_open=True, high_open=True)
    if not hasattr(estimator, "predict_proba"):
        raise ParameterError(
            f"smooth={smooth!r} needs a model with predict_proba; {type(estimator).__name__} has none"
        )
    return {"groups": windows.groups, "start_s": windows.start_s, "switch_rate": switch_rate}


@dataclass
class PCASweep:
    """Train and test accuracy against the number of principal components kept (Fig. 6)."""

    protocol: str
    n_components: list[int]
    train_mean: list[float]
    train_std: list[float]
    test_mean: list[float]
    test_std: list[float]

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def pca_sweep(
    windows: WindowSet,
    make_estimator: Callable[[int], BaseEstimator],
    *,
    n_components: Sequence[int],
    protocol: str = "runs",
    n_splits: int = 10,
    test_size: float = 0.3,
    seed: int = 0,
    progress: Callable[[int], None] | None = None,
) -> PCASweep:
    """Accuracy against PCA dimensions; ``make_estimator(d)`` builds the model keeping ``d``.

    Every dimension is scored on the same splits. All (dimension, split) pairs run in parallel.
    """
    dims = [int(d) for d in n_components]
    if not dims or min(dims) < 1:
        raise ParameterError(f"n_components must be positive integers, got {list(n_components)}")
    splits = _splits(windows, protocol, n_splits, test_size, seed)
    seeds = _split_seeds(seed, len(splits))
    classes = windows.classes
    tasks = [
        (make_estimator(d), windows.X, windows.y, tr, te, s, classes, {})
        for d in dims
        for (tr, te), s in zip(splits, seeds, strict=True)
    ]
    res = run_tasks(_fit_score, tasks, progress=progress)
    test = np.array([r["accuracy"] for r in res]).reshape(len(dims), len(splits))
    train = np.array([r["train_accuracy"] for r in res]).reshape(len(dims), len(splits))
    return PCASweep(
        protocol=protocol,
        n_components=dims,
        train_mean=train.mean(1).tolist(),
        train_std=train.std(1).tolist(),
        test_mean=test.mean(1).tolist(),
        test_std=test.std(1).tolist(),
    )
