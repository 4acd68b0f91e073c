"""Clusterers for time-ordered sequences that are not windowless: HMMs and the window method.

The windowless estimators (:mod:`feeler.models.windowless`) are compared, in Giguère &
Dudek's journal version (Autonomous Robots 26, 2009), with an HMM trained by EM and with a
window-based method. Here they are scikit-learn clusterers like the windowless ones —
``fit(X, groups=None)``, ``labels_``, ``predict`` — and save with skops (their fitted state is
plain arrays and scikit-learn objects):

:class:`GaussianHMMClustering`
    A Gaussian HMM (full covariances) trained by Baum–Welch (hmmlearn) from ``n_init`` random
    starts, the best log-likelihood kept; runs given by ``groups`` are separate sequences.
:class:`WindowlessHMM`
    feeler's combination: the windowless method finds the states the sequence stays in; a
    Gaussian HMM started at them (each class's mean and covariance, a sticky transition matrix
    with the labels' switch rate) learns its transitions — and, where the windowless objective
    says the result still stays in its states, its Gaussians — by Baum–Welch and decodes each
    sample with its neighbours (Viterbi).
:class:`WindowClustering`
    The window-based method as we read the journal version: cut each run into consecutive
    non-overlapping windows of ``window`` samples, describe every window by the mean and the
    log standard deviation of each feature, cluster these statistics with a full-covariance
    EM Gaussian mixture and give every sample its window's label. A window that straddles a
    terrain change is labelled as a whole — the weakness the windowless method removes.
"""

from __future__ import annotations

import itertools
import logging

import numpy as np
from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler._validation import check_choice, check_int, check_real
from feeler.errors import DataError
from feeler.models.windowless import WindowlessClustering, windowless_objective

__all__ = [
    "HMM_DEFAULTS",
    "REFINEMENTS",
    "GaussianHMMClustering",
    "WindowClustering",
    "WindowlessHMM",
    "run_lengths",
    "window_features",
]

logger = logging.getLogger(__name__)

#: Baum–Welch settings shared by both HMM clusterers (hmmlearn keywords).
HMM_DEFAULTS = {"n_iter": 100, "tol": 1e-3, "min_covar": 1e-3}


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


def _proper(hmm) -> bool:
    """Every state's covariance symmetric positive definite (a collapsed state is not)."""
    c = np.asarray(hmm.covars_, dtype=float)
    return bool(np.allclose(c, np.swapaxes(c, 1, 2))
                and (np.linalg.eigvalsh(c).min(axis=1) > 0).all())


def _int_seed(random_state) -> int:
    """An integer seed: ``random_state`` itself when it is one, else drawn from it."""
    if isinstance(random_state, int | np.integer) and not isinstance(random_state, bool):
        return int(random_state)
    return int(check_random_state(random_state).randint(2**31 - 1))


class _HMMBase(ClusterMixin, BaseEstimator):
    """Shared by the HMM clusterers: the fitted HMM is kept as arrays (``startprob_``,
    ``transmat_``, ``means_``, ``covars_``) and rebuilt in hmmlearn to decode."""

    def _check(self, X, groups, *, reset: bool):
        X = validate_data(self, X, reset=reset, dtype=np.float64,
                          ensure_min_samples=2 if reset else 1)
        return X, run_lengths(groups, X.shape[0])

    def _params(self) -> dict:
        return {
            "n_iter": check_int("n_iter", self.n_iter, low=1),
            "tol": check_real("tol", self.tol, low=0, low_open=True),
            "min_covar": check_real("min_covar", self.min_covar, low=0, low_open=True),
        }

    def _keep(self, hmm, X, lengths):
        self.startprob_ = np.asarray(hmm.startprob_, dtype=float)
        self.transmat_ = np.asarray(hmm.transmat_, dtype=float)
        self.means_ = np.asarray(hmm.means_, dtype=float)
        self.covars_ = np.asarray(hmm.covars_, dtype=float)
        self.log_likelihood_ = float(hmm.score(X, lengths))
        self.labels_ = np.asarray(hmm.predict(X, lengths), dtype=int)
        return self

    def _hmm(self):
        from hmmlearn.hmm import GaussianHMM

        check_is_fitted(self, "means_")
        k = self.means_.shape[0]
        hmm = GaussianHMM(k, covariance_type="full", init_params="", params="")
        hmm.startprob_, hmm.transmat_ = self.startprob_, self.transmat_
        hmm.means_, hmm.covars_ = self.means_, self.covars_
        hmm.n_features = self.means_.shape[1]
        return hmm

    def predict(self, X, groups=None) -> np.ndarray:
        """Viterbi states of a sequence, shape (n_samples,); ``groups`` separates runs."""
        check_is_fitted(self, "means_")
        X, lengths = self._check(X, groups, reset=False)
        return np.asarray(self._hmm().predict(X, lengths), dtype=int)

    def predict_proba(self, X, groups=None) -> np.ndarray:
        """Smoothed state posteriors (forward–backward), shape (n_samples, n_components)."""
        check_is_fitted(self, "means_")
        X, lengths = self._check(X, groups, reset=False)
        return self._hmm().predict_proba(X, lengths)

    def fit_predict(self, X, y=None, groups=None) -> np.ndarray:
        """Fit, then return ``labels_``."""
        return self.fit(X, groups=groups).labels_


class GaussianHMMClustering(_HMMBase):
    """Gaussian HMM clusterer trained by EM (Baum–Welch) from several random starts.

    Parameters
    ----------
    n_components : int, default=2
    n_init : int, default=5
        Random EM starts (seeds spawned from ``random_state``); the best log-likelihood wins —
        one start often stalls in a poor optimum.
    n_iter, tol, min_covar
        Baum–Welch settings (:data:`HMM_DEFAULTS`).
    random_state : int, optional

    Attributes
    ----------
    startprob_, transmat_, means_, covars_ : ndarray
        The fitted HMM (full covariances).
    labels_ : ndarray of int, shape (n_samples,)
        Viterbi states of the training sequence.
    log_likelihood_ : float

    Examples
    --------
    >>> from feeler.synth import switching_sequence
    >>> X, z = switching_sequence(n_samples=300, mean_stay=20, separation=4.0, noise=1.0,
    ...                           rng=np.random.default_rng(0))
    >>> hmm = GaussianHMMClustering(random_state=0).fit(X)
    >>> hmm.transmat_.shape, bool(np.diag(hmm.transmat_).min() > 0.8)
    ((2, 2), True)
    """

    def __init__(self, n_components: int = 2, *, n_init: int = 5, n_iter: int = 100,
                 tol: float = 1e-3, min_covar: float = 1e-3, random_state=None) -> None:
        self.n_components = n_components
        self.n_init = n_init
        self.n_iter = n_iter
        self.tol = tol
        self.min_covar = min_covar
        self.random_state = random_state

    def fit(self, X, y=None, groups=None) -> GaussianHMMClustering:
        from hmmlearn.hmm import GaussianHMM

        k = check_int("n_components", self.n_components, low=1)
        n_init = check_int("n_init", self.n_init, low=1)
        params = self._params()
        X, lengths = self._check(X, groups, reset=True)
        if X.shape[0] < k:
            raise DataError(f"n_samples={X.shape[0]} must be >= n_components={k}")
        seed = _int_seed(self.random_state)
        best, last = None, None
        for s in np.random.SeedSequence(seed).generate_state(n_init):
            hmm = GaussianHMM(k, covariance_type="full", random_state=int(s), **params)
            try:
                hmm.fit(X, lengths)
                score = hmm.score(X, lengths)
            except (ValueError, np.linalg.LinAlgError) as exc:
                logger.debug("hmm restart failed: %s", exc)
                last = exc
                continue
            if not _proper(hmm):
                logger.debug("hmm restart degenerated: a state's covariance is singular")
                last = "a state's covariance collapsed"
                continue
            if np.isfinite(score) and (best is None or score > best[0]):
                best = (score, hmm)
        if best is None:
            raise DataError(
                f"hmm: EM degenerated on {X.shape[0]} samples with k={k} ({last}); try a "
                "smaller k or more samples"
            )
        return self._keep(best[1], X, lengths)


def _sticky_hmm_from_labels(X, labels, k, lengths, seed, params, learn="stmc"):
    """A Gaussian HMM started at the classes of ``labels``: their means and covariances, a
    sticky transition matrix with the labels' switch rate, then Baum–Welch of the parameters
    ``learn`` names (hmmlearn's letters: ``s`` start, ``t`` transitions, ``m`` means, ``c``
    covariances)."""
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
    hmm = GaussianHMM(k, covariance_type="full", init_params="", params=learn, random_state=seed,
                      **params)
    hmm.startprob_ = np.full(k, 1.0 / k)
    hmm.transmat_ = np.full((k, k), eps / max(k - 1, 1))
    np.fill_diagonal(hmm.transmat_, 1.0 - eps if k > 1 else 1.0)
    hmm.means_, hmm.covars_ = means, covs
    hmm.fit(X, lengths)
    return hmm


#: The refinements of :class:`WindowlessHMM` (its ``refine``).
REFINEMENTS = ("select", "transitions", "full")
#: What each refinement lets Baum–Welch change (hmmlearn's parameter letters).
_LEARN = {"transitions": "st", "full": "stmc"}


class WindowlessHMM(_HMMBase):
    """A Gaussian HMM started at the windowless states, refined by Baum–Welch (feeler's own).

    The windowless fit finds the states the sequence stays in; the HMM adds what a pointwise
    classifier lacks, the neighbours: a sticky transition matrix and Viterbi decoding. Left
    free, Baum–Welch moves the Gaussians to the likelihood optimum — where the likelihood and
    the terrains disagree (a heavy-tailed feature, a textured terrain) it ends where an HMM
    ends from its own start and the windowless split is lost. ``refine`` says what it may
    change.

    Parameters
    ----------
    n_components : int, default=2
    refine : {"select", "transitions", "full"}, default="select"
        ``transitions``: keep the emissions — each state's Gaussian is the mean and covariance
        of the samples the windowless fit gave it — and learn only the start and transition
        probabilities, then decode (Viterbi): the windowless split, smoothed in time.
        ``full``: Baum–Welch of every parameter from that start. ``select``: both, and keep the
        one whose smoothed posteriors (forward–backward) have the lower windowless objective
        (:func:`~feeler.models.windowless_objective`): the free refinement is kept only where
        its states are ones the sequence stays in (a Gaussian HMM's own data), the windowless
        emissions where Baum–Welch wanders to a likelihood optimum that switches more.
    n_restarts, block : int
        Passed to :class:`~feeler.models.WindowlessClustering` (its restarts and temporal
        start).
    n_iter, tol, min_covar
        Baum–Welch settings.
    random_state : int, optional

    Attributes
    ----------
    windowless_labels_ : ndarray of int
        The windowless partition the HMM started from.
    refinement_ : str
        What the kept model learnt: ``transitions`` or ``full`` (``select`` keeps one of them).
    candidate_labels_, candidate_objectives_ : dict
        Viterbi states and windowless objective of each model fitted (``refine="select"``:
        both), by refinement.
    startprob_, transmat_, means_, covars_, labels_, log_likelihood_
        As :class:`GaussianHMMClustering`. Where Baum–Welch fails the windowless start is kept
        (``refined_`` False).
    """

    def __init__(self, n_components: int = 2, *, refine: str = "select",
                 n_restarts: int = 5, block: int = 10, n_iter: int = 100, tol: float = 1e-3,
                 min_covar: float = 1e-3, random_state=None) -> None:
        self.n_components = n_components
        self.refine = refine
        self.n_restarts = n_restarts
        self.block = block
        self.n_iter = n_iter
        self.tol = tol
        self.min_covar = min_covar
        self.random_state = random_state

    def fit(self, X, y=None, groups=None) -> WindowlessHMM:
        k = check_int("n_components", self.n_components, low=1)
        refine = check_choice("refine", self.refine, REFINEMENTS)
        params = self._params()
        X, lengths = self._check(X, groups, reset=True)
        wl = WindowlessClustering(k, n_restarts=self.n_restarts, block=self.block,
                                  random_state=self.random_state)
        labels = wl.fit_predict(X, groups=groups)
        self.windowless_labels_ = labels
        seed = _int_seed(self.random_state)
        kinds = ["transitions", "full"] if refine == "select" else [refine]
        fitted = {}
        for kind in kinds:
            try:
                hmm = _sticky_hmm_from_labels(X, labels, k, lengths, seed, params,
                                              learn=_LEARN[kind])
                if not _proper(hmm):
                    raise ValueError("a state's covariance collapsed")
                fitted[kind] = hmm
            except (ValueError, np.linalg.LinAlgError) as exc:
                logger.warning("windowless-hmm: Baum-Welch (%s) failed (%s)", kind, exc)
        if not fitted:
            return self._keep_start(X, labels, k, lengths)
        self.candidate_labels_ = {kind: np.asarray(h.predict(X, lengths), dtype=int)
                                  for kind, h in fitted.items()}
        # the windowless objective of each model's smoothed posteriors: lower where the
        # decoded states are ones the sequence stays in
        self.candidate_objectives_ = {
            kind: windowless_objective(h.predict_proba(X, lengths), groups)
            for kind, h in fitted.items()}
        kind = min(self.candidate_objectives_, key=self.candidate_objectives_.get)
        logger.debug("windowless-hmm: J %s, keeping %s", self.candidate_objectives_, kind)
        self.refinement_, self.refined_ = kind, True
        return self._keep(fitted[kind], X, lengths)

    def _keep_start(self, X, labels, k, lengths):
        """The windowless states as an HMM that does not smooth (Baum–Welch failed)."""
        from hmmlearn.hmm import GaussianHMM

        logger.warning("windowless-hmm: keeping the windowless states")
        d = X.shape[1]
        hmm = GaussianHMM(k, covariance_type="full", init_params="", params="")
        hmm.startprob_ = np.full(k, 1.0 / k)
        hmm.transmat_ = np.full((k, k), 1.0 / k)
        hmm.means_ = np.array([X[labels == c].mean(0) if (labels == c).any() else X.mean(0)
                               for c in range(k)])
        hmm.covars_ = np.stack([np.cov(X, rowvar=False).reshape(d, d) + 1e-6 * np.eye(d)] * k)
        self.refinement_, self.refined_ = "none", False
        self.candidate_labels_, self.candidate_objectives_ = {}, {}
        self._keep(hmm, X, lengths)
        self.labels_ = labels
        return self


class WindowClustering(ClusterMixin, BaseEstimator):
    """The window-based method: EM on per-window statistics, one label per window.

    Parameters
    ----------
    n_components : int, default=2
    window : int, default=10
        Samples per window (>= 2).
    n_init : int, default=5
        EM starts.
    reg_covar : float, default=1e-4
    random_state : int, optional

    Attributes
    ----------
    mixture_ : sklearn.mixture.GaussianMixture
        Fitted on the window statistics (:func:`window_features`).
    labels_ : ndarray of int, shape (n_samples,)
        Each sample's window's cluster.
    """

    def __init__(self, n_components: int = 2, *, window: int = 10, n_init: int = 5,
                 reg_covar: float = 1e-4, random_state=None) -> None:
        self.n_components = n_components
        self.window = window
        self.n_init = n_init
        self.reg_covar = reg_covar
        self.random_state = random_state

    def fit(self, X, y=None, groups=None) -> WindowClustering:
        k = check_int("n_components", self.n_components, low=1)
        window = check_int("window", self.window, low=2)
        check_int("n_init", self.n_init, low=1)
        check_real("reg_covar", self.reg_covar, low=0)
        X = validate_data(self, X, dtype=np.float64, ensure_min_samples=2)
        F, block = window_features(X, window=window, groups=groups)
        if F.shape[0] < k:
            raise DataError(f"{F.shape[0]} windows of {window} samples, fewer than k={k}")
        self.mixture_ = GaussianMixture(k, covariance_type="full", n_init=self.n_init,
                                        reg_covar=self.reg_covar,
                                        random_state=self.random_state).fit(F)
        self.labels_ = self.mixture_.predict(F)[block]
        return self

    def predict(self, X, groups=None) -> np.ndarray:
        """Label each sample with its window's cluster, shape (n_samples,)."""
        check_is_fitted(self, "mixture_")
        X = validate_data(self, X, reset=False, dtype=np.float64)
        F, block = window_features(X, window=int(self.window), groups=groups)
        return self.mixture_.predict(F)[block]

    def fit_predict(self, X, y=None, groups=None) -> np.ndarray:
        """Fit, then return ``labels_``."""
        return self.fit(X, groups=groups).labels_
