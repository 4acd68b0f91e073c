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

import numpy as np
from scipy import sparse
from sklearn.cluster import KMeans
from sklearn.neighbors import NearestNeighbors
from sklearn.utils import check_random_state

from feeler._validation import check_int
from feeler.models.windowless import (
    _guarded_objective,
    _log_resp,
    _posteriors,
    _softmax_backward,
    _WindowlessBase,
)

__all__ = ["WindowlessKNN"]

#: Bound on the membership logits (a membership never gets below about e⁻⁴⁰ of another).
MAX_LOGIT = 20.0


def _penalised_knn(theta, A, mask, k, min_weight):
    """Penalised ``J`` of ``P = A softmax(a)`` and its gradient w.r.t. the logits ``a``."""
    Q = _posteriors(theta.reshape(-1, k))
    P = A @ Q
    J, G = _guarded_objective(P, mask, min_weight)
    return J, _softmax_backward(Q, A.T @ G).ravel()  # A.T @ G = dJ/dQ, (m, k)


class WindowlessKNN(_WindowlessBase):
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
        Starts, taking turns as in :class:`~feeler.models.WindowlessClustering` (temporal, slow,
        then EM): each gives the prototypes initial memberships; the lowest penalised ``J``
        wins.
    max_iter : int, default=200
        L-BFGS-B iterations per restart.
    block : int, default=10
        Samples per block of the temporal start (the slow start alternates with it);
        ``0`` leaves only EM starts.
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
    >>> from feeler.evaluation import best_permutation_accuracy
    >>> from feeler.synth import switching_sequence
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
        check_int("n_prototypes", self.n_prototypes, low=1)
        check_int("n_neighbors", self.n_neighbors, low=1)
        return super()._check_params()

    def _averaging(self, Z) -> sparse.csr_matrix:
        """``A`` (n, m): 1 / n_neighbors on each sample's nearest prototypes."""
        return self._nn.kneighbors_graph(Z, mode="connectivity") / self._nn.n_neighbors

    def fit(self, X, y=None, groups=None):
        """Fit to a time-ordered sequence (``groups``: run id per sample, as in
        :meth:`WindowlessClustering.fit`)."""
        k, Z, mask = self._prepare(X, groups)
        rs = check_random_state(self.random_state)
        m = min(int(self.n_prototypes), len(np.unique(Z, axis=0)))
        protos = KMeans(m, n_init=1, random_state=rs.randint(2**31 - 1)).fit(Z).cluster_centers_
        self._nn = NearestNeighbors(n_neighbors=min(int(self.n_neighbors), m)).fit(protos)
        self.prototypes_ = protos * self._scale + self._center
        A = self._averaging(Z)
        if k == 1:
            self.memberships_, self.n_iter_ = np.ones((m, 1)), 0
            return self._record(A @ self.memberships_, mask)

        def thetas():
            for kind, mu, U, w in self._starts(Z, mask, k, rs):
                # Memberships of the prototypes under the starting Gaussians, as logits.
                L = _log_resp(protos, mu, U, np.maximum(w, 1e-3))[0]
                yield kind, np.clip(L - L.mean(axis=1, keepdims=True), -MAX_LOGIT,
                                    MAX_LOGIT).ravel()

        theta, self.n_iter_ = self._optimise(
            _penalised_knn, thetas(), (A, mask, k, float(self.min_weight)),
            [(-MAX_LOGIT, MAX_LOGIT)] * (m * k),
        )
        self.memberships_ = _posteriors(theta.reshape(m, k))
        return self._record(A @ self.memberships_, mask)

    def predict_proba(self, X) -> np.ndarray:
        """Mean membership of each sample's nearest prototypes, shape (n_samples, k)."""
        return self._averaging(self._standardise(X)) @ self.memberships_
