"""Unsupervised terrain clustering of time-ordered sequences: the windowless method and rivals.

Giguère & Dudek (RSS 2008; Autonomous Robots 26, 2009) compare their windowless clustering with
EM on the pooled samples and with a window-based method. This module runs them all on the same
sequences and scores them the same way:

``windowless``
    :class:`~feeler.models.WindowlessClustering` (``groups`` drops pairs across runs).
``windowless-linear``
    :class:`~feeler.models.WindowlessLinear`: the same objective for linear (multinomial
    logistic) posteriors, as the journal version allows.
``windowless-knn``
    :class:`~feeler.models.WindowlessKNN`: the same objective for nearest-prototype
    posteriors (64 k-means prototypes, 8 neighbours), the journal version's other classifier.
``gmm``
    :class:`sklearn.mixture.GaussianMixture`, EM, full covariances, ``n_init=5``.
``kmeans``
    :class:`sklearn.cluster.KMeans`.
``hmm``
    :class:`hmmlearn.hmm.GaussianHMM` (full covariances) trained by EM (Baum–Welch); the runs
    given by ``groups`` are separate sequences (``lengths``), so no transition crosses a run.
    EM starts ``n_init=5`` times (as many as the windowless restarts; seeds spawned from
    ``seed``) and the best log-likelihood is kept: one start often stalls in a poor optimum.
``windowless-hmm``
    feeler's combination: the windowless method finds the states (the partition the sequence
    stays in); a Gaussian HMM started at them — each class's mean and covariance, a sticky
    transition matrix with the labels' switch rate — is refined by Baum–Welch and decodes
    every sample with its neighbours (Viterbi). The windowless start keeps EM in the basin
    of the terrains where the likelihood alone would split kinds of sample.
``window``
    The window-based method, as we read the journal version's comparison: cut each run into
    consecutive non-overlapping windows of ``window`` samples (default 10), describe every
    window by the mean and the log standard deviation of each feature, cluster these window
    statistics with a full-covariance EM Gaussian mixture, and give every sample its window's
    label. (With the raw covariance instead of log σ, EM split the skewed spread of the nuisance
    feature and the method fell to chance on the synthetic set.) A window that straddles a
    terrain change is labelled as a whole — the weakness the windowless method removes.

Scores: accuracy under the best label permutation and the adjusted Rand index; time is the
wall-clock fit-and-predict time in seconds.

Data sets, each returning ``(X, z, groups)`` in time order:
:func:`switching_data` (synthetic fast switching), :func:`recording_switching_data` (one
labelled drive over alternating surfaces, e.g. from the rod simulator; the drive itself is made
in ``feeler.cli.cluster.rod_switching_data``, as evaluation may not import ``synth``) and
:func:`dataset_switching_data` (runs of two classes of a recorded dataset such as BorealTC,
interleaved).
"""

from __future__ import annotations

import itertools
import logging
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.metrics import adjusted_rand_score
from sklearn.mixture import GaussianMixture
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from threadpoolctl import threadpool_limits

from feeler._registry import Registry
from feeler.errors import DataError, ParameterError
from feeler.features import FeatureExtractor
from feeler.models.windowless import (
    WindowlessClustering,
    best_permutation_accuracy,
    switching_sequence,
)
from feeler.models.windowless_knn import WindowlessKNN
from feeler.models.windowless_linear import WindowlessLinear
from feeler.signals import Dataset, Recording, WindowSet, make_windows

__all__ = [
    "CLUSTERING_METHODS",
    "SWITCHING",
    "SYNTHETIC_SETS",
    "TEXTURED",
    "cluster_sequence",
    "compare_methods",
    "dataset_switching_data",
    "recording_switching_data",
    "run_lengths",
    "switching_data",
    "window_features",
]

logger = logging.getLogger(__name__)

#: Clustering methods by name: ``fn(X, k, groups, seed, **params) -> labels``.
CLUSTERING_METHODS: Registry[Callable[..., np.ndarray]] = Registry("clustering method")

#: Fast switching between two Gaussian states: means 2 apart on feature 0 with unit noise, a
#: nuisance feature 1 with noise 2.5. EM on the pooled samples splits the nuisance; the data
#: are exactly a Gaussian HMM, so the HMM (which also decodes with context) is best here.
SWITCHING = dict(n_samples=2000, mean_stay=20, separation=2.0, noise=(1.0, 2.5))
#: Fast switching where one terrain is *textured*: half its samples are shifted by 8 on feature
#: 1, level with the other terrain (see :func:`~feeler.models.windowless.switching_sequence`).
#: The likelihood (EM, HMM) prefers the split into kinds of sample; the windowless objective
#: prefers the states the sequence stays in.
TEXTURED = dict(n_samples=2000, mean_stay=20, separation=2.0, noise=1.0, texture=8.0)
#: The synthetic sequences by the name ``--data`` gives them.
SYNTHETIC_SETS = {"synthetic-switching": SWITCHING, "synthetic-textured": TEXTURED}


def run_lengths(groups, n: int) -> np.ndarray:
    """Lengths of the maximal stretches of equal consecutive ``groups`` (they sum to ``n``).

    ``None`` means one run of ``n`` samples. These are hmmlearn's ``lengths``.

    >>> run_lengths(["a", "a", "b", "b", "b", "a"], 6).tolist()
    [2, 3, 1]
    """
    if groups is None:
        return np.array([n])
    g = np.asarray(groups).ravel()
    if g.shape[0] != n:
        raise DataError(f"groups must hold one run id per sample ({n}), got {g.shape[0]}")
    if n == 0:
        return np.zeros(0, dtype=int)
    cuts = np.flatnonzero(g[1:] != g[:-1]) + 1
    return np.diff(np.concatenate([[0], cuts, [n]]))


def window_features(X: np.ndarray, *, window: int, groups=None) -> tuple[np.ndarray, np.ndarray]:
    """Mean and log standard deviation of every block of ``window`` samples within a run.

    Each run is cut into ``ceil(len / window)`` consecutive blocks (the last may be shorter; a
    last block of one sample joins the previous one so its spread exists).

    Returns
    -------
    F : ndarray, shape (n_blocks, 2 d)
        Block mean of every feature, then ``log σ`` of every feature (``ddof=0``;
        ``½ log(σ² + 1e-12)``). The log makes the skewed sample spread close to Gaussian,
        which the mixture that clusters the blocks assumes.
    block : ndarray of int, shape (n_samples,)
        Block index of every sample.

    Examples
    --------
    >>> F, block = window_features(np.arange(6.0)[:, None], window=3)
    >>> F[:, 0].tolist(), block.tolist()
    ([1.0, 4.0], [0, 0, 0, 1, 1, 1])
    """
    n = X.shape[0]
    block = np.empty(n, dtype=int)
    feats = []
    start = 0
    for length in run_lengths(groups, n):
        edges = [*range(0, length, window), length]
        if len(edges) > 2 and edges[-1] - edges[-2] < 2:
            edges.pop(-2)
        for a, b in itertools.pairwise(edges):
            seg = X[start + a : start + b]
            block[start + a : start + b] = len(feats)
            feats.append(np.concatenate([seg.mean(axis=0), 0.5 * np.log(seg.var(axis=0) + 1e-12)]))
        start += length
    return np.asarray(feats), block


@CLUSTERING_METHODS.register("windowless")
def _windowless(X, k, groups, seed, **params):
    return WindowlessClustering(k, random_state=seed, **params).fit_predict(X, groups=groups)


@CLUSTERING_METHODS.register("windowless-linear")
def _windowless_linear(X, k, groups, seed, **params):
    return WindowlessLinear(k, random_state=seed, **params).fit_predict(X, groups=groups)


@CLUSTERING_METHODS.register("windowless-knn")
def _windowless_knn(X, k, groups, seed, **params):
    return WindowlessKNN(k, random_state=seed, **params).fit_predict(X, groups=groups)


@CLUSTERING_METHODS.register("gmm")
def _gmm(X, k, groups, seed, **params):
    params.setdefault("n_init", 5)
    return GaussianMixture(k, covariance_type="full", random_state=seed, **params).fit_predict(X)


@CLUSTERING_METHODS.register("kmeans")
def _kmeans(X, k, groups, seed, **params):
    params.setdefault("n_init", 10)
    return KMeans(k, random_state=seed, **params).fit_predict(X)


#: Baum–Welch settings of both HMM methods (hmmlearn keywords; a method's params override them).
HMM_DEFAULTS = {"n_iter": 100, "tol": 1e-3, "min_covar": 1e-3}


@CLUSTERING_METHODS.register("hmm")
def _hmm(X, k, groups, seed, *, n_init: int = 5, **params):
    from hmmlearn.hmm import GaussianHMM

    if isinstance(n_init, bool) or not isinstance(n_init, int | np.integer) or n_init < 1:
        raise ParameterError(f"n_init must be an integer >= 1, got {n_init!r}")
    lengths = run_lengths(groups, X.shape[0])
    params = {**HMM_DEFAULTS, **params}
    best = None
    seeds = np.random.SeedSequence(seed).generate_state(int(n_init))
    for s in seeds:
        hmm = GaussianHMM(k, covariance_type="full", random_state=int(s), **params)
        try:
            hmm.fit(X, lengths)
            score = hmm.score(X, lengths)
        except (ValueError, np.linalg.LinAlgError) as exc:
            logger.debug("hmm restart failed: %s", exc)
            last = exc
            continue
        if best is None or score > best[0]:
            best = (score, hmm)
    if best is None:
        raise DataError(
            f"hmm: EM degenerated on {X.shape[0]} samples with k={k} ({last}); try a smaller k "
            "or more samples"
        )
    return best[1].predict(X, lengths)


def _hmm_from_labels(X, labels, k, lengths, seed, params):
    """A Gaussian HMM started at the classes of ``labels``: their means and covariances, a
    sticky transition matrix with the labels' switch rate, then Baum–Welch."""
    from hmmlearn.hmm import GaussianHMM

    d = X.shape[1]
    pooled = np.atleast_2d(np.cov(X, rowvar=False)) + 1e-6 * np.eye(d)
    means, covs = np.empty((k, d)), np.empty((k, d, d))
    for c in range(k):
        Xc = X[labels == c]
        means[c] = Xc.mean(axis=0) if len(Xc) else X.mean(axis=0)
        covs[c] = (np.atleast_2d(np.cov(Xc, rowvar=False)) + 1e-6 * np.eye(d)
                   if len(Xc) > d else pooled)
    cuts = np.cumsum(lengths)[:-1]
    pairs = np.ones(len(labels) - 1, dtype=bool)
    pairs[cuts - 1] = False  # no switch counted across runs
    eps = float(np.clip(np.mean(labels[1:][pairs] != labels[:-1][pairs]) if pairs.any() else 0.1,
                        1e-3, 0.5))
    hmm = GaussianHMM(k, covariance_type="full", init_params="", random_state=seed,
                      **{**HMM_DEFAULTS, **params})
    hmm.startprob_ = np.full(k, 1.0 / k)
    hmm.transmat_ = np.full((k, k), eps / max(k - 1, 1))
    np.fill_diagonal(hmm.transmat_, 1.0 - eps if k > 1 else 1.0)
    hmm.means_, hmm.covars_ = means, covs
    hmm.fit(X, lengths)
    return hmm.predict(X, lengths)


@CLUSTERING_METHODS.register("windowless-hmm")
def _windowless_hmm(X, k, groups, seed, *, windowless: dict | None = None, **params):
    labels = WindowlessClustering(k, random_state=seed, **(windowless or {})).fit_predict(
        X, groups=groups)
    try:
        return _hmm_from_labels(X, labels, k, run_lengths(groups, X.shape[0]), seed, params)
    except (ValueError, np.linalg.LinAlgError) as exc:
        logger.warning("windowless-hmm: Baum-Welch failed (%s); keeping the windowless labels",
                       exc)
        return labels


@CLUSTERING_METHODS.register("window")
def _window(X, k, groups, seed, *, window: int = 10, **params):
    if isinstance(window, bool) or not isinstance(window, int | np.integer) or window < 2:
        raise ParameterError(f"window must be an integer >= 2 samples, got {window!r}")
    F, block = window_features(X, window=int(window), groups=groups)
    if F.shape[0] < k:
        raise DataError(f"{F.shape[0]} windows of {window} samples, fewer than k={k}")
    params.setdefault("reg_covar", 1e-4)
    params.setdefault("n_init", 5)
    gm = GaussianMixture(k, covariance_type="full", random_state=seed, **params)
    return gm.fit_predict(F)[block]


def cluster_sequence(
    X, *, method: str, k: int = 2, groups=None, seed: int = 0, **params: Any
) -> tuple[np.ndarray, float]:
    """Cluster a time-ordered sequence with one named method.

    Parameters
    ----------
    X : array-like, shape (n_samples, n_features)
        Feature vectors in time order.
    method : str
        A name in :data:`CLUSTERING_METHODS` (windowless, gmm, kmeans, hmm, window).
    k : int, default=2
        Number of clusters.
    groups : array-like, shape (n_samples,), optional
        Run id of every sample; consecutive equal ids form one run.
    seed : int
        Random state of the method.
    **params
        Passed to the method (``window=`` samples for ``window``; estimator keywords otherwise).

    Returns
    -------
    labels : ndarray of int, shape (n_samples,)
    seconds : float
        Wall-clock time of fit and predict (BLAS limited to one thread).
    """
    fn = CLUSTERING_METHODS.get(method)
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ParameterError(f"k must be an integer >= 1, got {k!r}")
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] < max(2, k):
        raise DataError(f"X must have shape (n_samples >= max(2, k), n_features), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise DataError("X holds NaN or infinite values")
    run_lengths(groups, X.shape[0])  # validates the length of groups
    t0 = time.perf_counter()
    with threadpool_limits(limits=1):  # small matrices: one BLAS thread is fastest
        labels = np.asarray(fn(X, int(k), groups, int(seed), **params), dtype=int)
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
) -> list[dict[str, Any]]:
    """Run several methods on one sequence; one dict per method.

    Each dict holds ``method``, ``k``, ``n_samples``, ``accuracy`` (best label permutation),
    ``ari`` (adjusted Rand index) and ``seconds``. ``params`` maps a method name to its keywords.
    """
    z_true = np.asarray(z_true).ravel()
    params = params or {}
    out = []
    for m in methods:
        labels, secs = cluster_sequence(X, method=m, k=k, groups=groups, seed=seed,
                                        **params.get(m, {}))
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


# -- data sets ---------------------------------------------------------------------------------


def switching_data(*, seed: int = 0, preset: str = "synthetic-switching", **overrides: Any):
    """(a) Synthetic fast switching: :func:`switching_sequence` with a preset.

    ``preset`` names an entry of :data:`SYNTHETIC_SETS` (:data:`SWITCHING` or
    :data:`TEXTURED`); ``overrides`` change its settings. Returns ``(X, z, groups)``; one run
    (``groups`` all zero).
    """
    if preset not in SYNTHETIC_SETS:
        raise ParameterError(
            f"unknown synthetic sequence {preset!r}; choose from {', '.join(SYNTHETIC_SETS)}"
        )
    kw = {**SYNTHETIC_SETS[preset], **overrides}
    X, z = switching_sequence(**kw, rng=np.random.default_rng(seed))
    return X, z, np.zeros(len(z), dtype=int)


def window_pipeline_features(w: WindowSet, *, features: str = "paper8", pca: int | None = 2):
    """Features of every window → standardise → PCA (the paper keeps 2 components)."""
    steps = [FeatureExtractor(features, channels=list(w.channels)), StandardScaler()]
    if pca is not None:
        n_feat = len(w.channels) * 8 if features == "paper8" else None
        if n_feat is not None and pca > n_feat:
            raise ParameterError(f"pca must be <= {n_feat} features, got {pca}")
        steps.append(PCA(pca, random_state=0))
    return make_pipeline(*steps).fit_transform(w.X)


def recording_switching_data(
    rec: Recording,
    *,
    classes: Sequence[str],
    window_s: float,
    features: str = "paper8",
    pca: int | None = 2,
):
    """(b) One labelled drive over several surfaces (e.g. the rod simulator's
    :func:`~feeler.synth.synth_rod_sequence`) as a sequence of windows.

    Windows of ``window_s`` (a window over a change takes the majority label) → features →
    standardise → PCA.

    Returns
    -------
    X : ndarray, shape (n_windows, pca or n_features)
    z : ndarray of int
        Index of each window's label in ``classes``.
    groups : ndarray of str
        The recording's run id (one run).
    """
    classes = list(classes)
    w = make_windows([rec], window_s=window_s, straddle="majority")
    extra = sorted(set(w.y.tolist()) - set(classes))
    if extra:
        raise DataError(f"{rec.source}: labels {extra} are not in classes {classes}")
    X = window_pipeline_features(w, features=features, pca=pca)
    z = np.array([classes.index(c) for c in w.y])
    return X, z, w.groups


def dataset_switching_data(
    ds: Dataset | Sequence,
    *,
    classes: Sequence[str],
    window_s: float,
    hop_s: float | None = None,
    features: str = "paper8",
    pca: int | None = 2,
):
    """(c) Runs of a recorded dataset (e.g. BorealTC), interleaved into one sequence.

    Windows of the runs of ``classes`` are put in time order within each run, and the runs are
    interleaved class by class (A₁, B₁, A₂, B₂, …, then the leftovers), so the switch points are
    the run boundaries. ``groups`` are the runs: no method compares windows across a boundary.

    Returns
    -------
    X : ndarray, shape (n_windows, pca or n_features)
    z : ndarray of int
        Index of each window's class in ``classes``.
    groups : ndarray of str
        Run id of every window.
    """
    classes = list(classes)
    if len(classes) < 2 or len(set(classes)) != len(classes):
        raise ParameterError(f"classes must name >= 2 distinct classes, got {classes}")
    recs = list(ds)
    have = sorted({r.label for r in recs})
    missing = [c for c in classes if c not in have]
    if missing:
        raise DataError(f"classes {missing} not in the dataset; it has {have}")
    by_class = [[r for r in recs if r.label == c] for c in classes]
    order = []
    for i in range(max(len(b) for b in by_class)):
        order += [b[i] for b in by_class if i < len(b)]
    w = make_windows(order, window_s=window_s, hop_s=hop_s)
    idx = np.lexsort((w.start_s, _first_seen(w.groups)))
    w = w.subset(idx)
    X = window_pipeline_features(w, features=features, pca=pca)
    z = np.array([classes.index(c) for c in w.y])
    return X, z, w.groups


def _first_seen(g: np.ndarray) -> np.ndarray:
    """Rank of each group by its first appearance (keeps the run order of the input)."""
    _, first, inv = np.unique(g, return_index=True, return_inverse=True)
    return np.argsort(np.argsort(first))[inv]
