"""The windowless objective for a nearest-neighbour classifier (Giguère & Dudek, AuRo 26, 2009).

The journal version of the windowless method trains a k-nearest-neighbour classifier by the
same objective as the Gaussian mixture. Here the neighbours are ``n_prototypes`` k-means
centres of the (standardised) data, fixed once; each prototype carries soft class memberships
``Q[j] = softmax(a_j)``, and the posterior of a sample is the mean membership of its
``n_neighbors`` nearest prototypes, ``P = A Q`` with a fixed averaging matrix ``A``. Only the
memberships are learned, by L-BFGS-B on ``J`` with the mass guard of
:class:`~feeler.models.WindowlessClustering`. The classes may take any shape the prototypes
can tile — no Gaussian or linear boundary is assumed.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy import sparse
from scipy.optimize import minimize
from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.cluster import KMeans
from sklearn.mixture import GaussianMixture
from sklearn.neighbors import NearestNeighbors
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler.errors import DataError, ParameterError
from feeler.models.windowless import (
    MASS_PENALTY,
    _block_start,
    _check_int,
    _check_real,
    _log_resp,
    _objective_and_grad,
    _pair_mask,
    _posteriors,
)

__all__ = ["WindowlessKNN"]

logger = logging.getLogger(__name__)

#: Bound on the membership logits (a membership never gets below about e⁻⁴⁰ of another).
MAX_LOGIT = 20.0


def _penalised_knn(theta, A, mask, k, min_weight):
    """Penalised ``J`` of ``P = A softmax(a)`` and its gradient w.r.t. the logits ``a``."""
    n = A.shape[0]
    Q = _posteriors(theta.reshape(-1, k))
    P = A @ Q
    J, G = _objective_and_grad(P, mask)
    mass = P.mean(axis=0)
    unit = max(min_weight, 1e-3)
    short = np.clip(min_weight - mass, 0, None) / unit
    J += MASS_PENALTY * n * float((short**2).sum())
    G = G - (2 * MASS_PENALTY * short / unit)[None, :]
    GQ = A.T @ G  # dJ/dQ, (m, k)
    return J, (Q * (GQ - (GQ * Q).sum(axis=1, keepdims=True))).ravel()


class WindowlessKNN(ClusterMixin, BaseEstimator):
    """A nearest-prototype classifier whose class memberships minimise the windowless ``J``.

    Parameters
    ----------
    n_components : int, default=2
        Number of classes ``k``. ``k = 1`` is accepted for completeness (``J = 0``).
    n_prototypes : int, default=64
        k-means centres that serve as the neighbours (at most ``n_samples``).
    n_neighbors : int, default=8
        Prototypes averaged for each sample (at most ``n_prototypes``).
    n_restarts : int, default=5
        Starts, taking turns as in :class:`~feeler.models.WindowlessClustering` (temporal,
        then EM): each gives the prototypes initial memberships; the lowest penalised ``J``
        wins.
    max_iter : int, default=200
        L-BFGS-B iterations per restart.
    block : int, default=10
        Samples per block of the temporal start; ``0`` leaves only EM starts.
    min_weight : float, default=0.05
        Degeneracy guard in ``[0, 1/k)`` (mean posterior mass below it is penalised).
    random_state : int, RandomState or None

    Attributes
    ----------
    prototypes_ : ndarray, shape (n_prototypes, n_features)
        The neighbours, in the units of ``X``.
    memberships_ : ndarray, shape (n_prototypes, n_components)
        Soft class memberships of the prototypes (rows sum to 1).
    labels_ : ndarray, shape (n_samples,)
    objective_ : float
        Windowless ``J`` of the training posteriors (without the penalty).
    n_iter_ : int
    n_features_in_ : int

    Examples
    --------
    >>> from feeler.models import best_permutation_accuracy, switching_sequence
    >>> X, z = switching_sequence(n_samples=400, mean_stay=20, separation=3.0, noise=1.0,
    ...                           rng=np.random.default_rng(0))
    >>> knn = WindowlessKNN(n_prototypes=32, random_state=0).fit(X)
    >>> knn.memberships_.shape, bool(best_permutation_accuracy(z, knn.labels_) > 0.85)
    ((32, 2), True)
    """

    def __init__(
        self,
        n_components: int = 2,
        *,
        n_prototypes: int = 64,
        n_neighbors: int = 8,
        n_restarts: int = 5,
        max_iter: int = 200,
        block: int = 10,
        min_weight: float = 0.05,
        random_state=None,
    ) -> None:
        self.n_components = n_components
        self.n_prototypes = n_prototypes
        self.n_neighbors = n_neighbors
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.block = block
        self.min_weight = min_weight
        self.random_state = random_state

    def _check_params(self) -> int:
        k = _check_int("n_components", self.n_components, 1)
        _check_int("n_prototypes", self.n_prototypes, 1)
        _check_int("n_neighbors", self.n_neighbors, 1)
        _check_int("n_restarts", self.n_restarts, 1)
        _check_int("max_iter", self.max_iter, 1)
        if _check_int("block", self.block, 0) == 1:
            raise ParameterError("block must be 0 (no temporal start) or >= 2 samples, got 1")
        _check_real("min_weight", self.min_weight, 0.0, 1.0 / k)
        return k

    def _averaging(self, Z) -> sparse.csr_matrix:
        """``A`` (n, m): 1 / n_neighbors on each sample's nearest prototypes."""
        idx = self._nn.kneighbors(Z, return_distance=False)
        n, kk = idx.shape
        return sparse.csr_matrix(
            (np.full(n * kk, 1.0 / kk), idx.ravel(), np.arange(0, n * kk + 1, kk)),
            shape=(n, self._nn.n_samples_fit_),
        )

    def fit(self, X, y=None, groups=None):
        """Fit to a time-ordered sequence (``groups``: run id per sample, as in
        :meth:`WindowlessClustering.fit`)."""
        k = self._check_params()
        X = validate_data(self, X, dtype=[np.float64, np.float32], ensure_min_samples=2)
        X = X.astype(np.float64)
        n = X.shape[0]
        if n < k:
            raise DataError(f"n_samples={n} must be >= n_components={k}")
        mask = _pair_mask(n, groups)
        if not mask.any():
            raise DataError("no two consecutive samples share a group; J needs within-run pairs")
        self._center = X.mean(axis=0)
        scale = X.std(axis=0)
        self._scale = np.where(scale > 0, scale, 1.0)
        Z = (X - self._center) / self._scale
        rs = check_random_state(self.random_state)
        m = min(int(self.n_prototypes), len(np.unique(Z, axis=0)))
        protos = KMeans(m, n_init=1, random_state=rs.randint(2**31 - 1)).fit(Z).cluster_centers_
        self._nn = NearestNeighbors(n_neighbors=min(int(self.n_neighbors), m)).fit(protos)
        self.prototypes_ = protos * self._scale + self._center
        A = self._averaging(Z)
        if k == 1:
            self.memberships_, self.n_iter_ = np.ones((m, 1)), 0
            return self._finish(A, mask)

        seeds = rs.randint(np.iinfo(np.int32).max, size=self.n_restarts)
        best = None
        for r, seed in enumerate(seeds):
            start = _block_start(Z, mask, k, int(self.block), int(seed), 1e-6) if (
                self.block and r % 3 == 0) else None
            if start is not None:
                mu, U, w = start
            else:
                gm = GaussianMixture(
                    k, covariance_type="full", reg_covar=1e-6, max_iter=50,
                    init_params=("k-means++", "random_from_data")[r % 2], random_state=int(seed),
                ).fit(Z)
                mu, U, w = gm.means_, gm.precisions_cholesky_, gm.weights_
            # Memberships of the prototypes under the starting Gaussians, as logits.
            L = _log_resp(protos, mu, U, np.maximum(w, 1e-3))[0]
            a0 = np.clip(L - L.mean(axis=1, keepdims=True), -MAX_LOGIT, MAX_LOGIT)
            res = minimize(
                _penalised_knn, a0.ravel(), args=(A, mask, k, float(self.min_weight)), jac=True,
                method="L-BFGS-B", bounds=[(-MAX_LOGIT, MAX_LOGIT)] * a0.size,
                options={"maxiter": int(self.max_iter)},
            )
            f = float(res.fun) if np.isfinite(res.fun) else np.inf
            logger.debug("restart %d: J=%.4g after %d iterations", r, f, res.nit)
            if best is None or f < best[0]:
                best = (f, res.x, int(res.nit))
        _, theta, self.n_iter_ = best
        self.memberships_ = _posteriors(theta.reshape(m, k))
        return self._finish(A, mask)

    def _finish(self, A, mask):
        P = A @ self.memberships_
        self.objective_ = float(_objective_and_grad(P, mask)[0])
        self.labels_ = np.argmax(P, axis=1)
        return self

    def predict_proba(self, X) -> np.ndarray:
        """Mean membership of each sample's nearest prototypes, shape (n_samples, k)."""
        check_is_fitted(self, "memberships_")
        X = validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        Z = (X.astype(np.float64) - self._center) / self._scale
        return self._averaging(Z) @ self.memberships_

    def predict(self, X) -> np.ndarray:
        """The most probable class of every sample."""
        return np.argmax(self.predict_proba(X), axis=1)

    def fit_predict(self, X, y=None, groups=None) -> np.ndarray:
        """Fit, then return ``labels_``."""
        return self.fit(X, groups=groups).labels_
