"""The windowless objective for a linear classifier (Giguère & Dudek, AuRo 26, 2009).

The journal version of the windowless method notes that the objective does not need a
generative model: any classifier with posteriors ``p(c | x, θ)`` can be trained by it. This is
the linear one — multinomial logistic posteriors ``P = softmax(X W + b)`` — with the same
``J``, the same mass guard against collapse and the same starts as
:class:`~feeler.models.WindowlessClustering`. Its classes are separated by hyperplanes rather
than quadrics, so it has fewer parameters (``k (d + 1)`` rather than ``k (d + 1)(d + 2) / 2``)
and cannot wrap one class around another.
"""

from __future__ import annotations

import numpy as np
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler._validation import check_real
from feeler.models.windowless import (
    _guarded_objective,
    _posteriors,
    _softmax_backward,
    _WindowlessBase,
)

__all__ = ["WindowlessLinear"]

#: Bound on every weight and bias, in standardised units (keeps posteriors differentiable).
MAX_WEIGHT = 30.0


def _lda_start(mu, cov, w):
    """Linear discriminant of Gaussians with the pooled covariance: ``W`` (d, k), ``b`` (k,)."""
    pooled = np.einsum("k,kab->ab", w, cov) + 1e-6 * np.eye(mu.shape[1])
    A = np.linalg.solve(pooled, mu.T)  # Σ⁻¹ μ_c as columns
    b = -0.5 * np.einsum("ka,ak->k", mu, A) + np.log(w)
    scale = max(1.0, np.abs(A).max() / (0.5 * MAX_WEIGHT), np.abs(b).max() / (0.5 * MAX_WEIGHT))
    return A / scale, b / scale


def _penalised_linear(theta, Z, mask, k, min_weight, alpha):
    """Penalised ``J`` of ``softmax(Z W + b)`` and its gradient w.r.t. ``θ = (W, b)``."""
    n, d = Z.shape
    W, b = theta[: d * k].reshape(d, k), theta[d * k :]
    P = _posteriors(Z @ W + b)
    J, G = _guarded_objective(P, mask, min_weight)
    J += alpha * n * float((W**2).sum())
    GL = _softmax_backward(P, G)
    gW = Z.T @ GL + 2 * alpha * n * W
    return J, np.concatenate([gW.ravel(), GL.sum(axis=0)])


class WindowlessLinear(_WindowlessBase):
    """Linear (multinomial logistic) posteriors fitted by the windowless objective.

    Parameters
    ----------
    n_components : int, default=2
        Number of classes ``k``. ``k = 1`` is accepted for completeness: one class, zero
        weights, ``J = 0``.
    n_restarts : int, default=5
        Starts (temporal, slow, then EM, taking turns as in
        :class:`~feeler.models.WindowlessClustering`); the lowest penalised ``J`` is kept.
        Each start is the linear discriminant of its Gaussians (pooled covariance).
    max_iter : int, default=200
        L-BFGS-B iterations per restart.
    alpha : float, default=1e-4
        Ridge penalty ``alpha · n · ||W||²`` (standardised units): without it ``J`` can keep
        falling as the posteriors sharpen, and the weights grow without end.
    block : int, default=10
        Samples per block of the temporal start (the slow start alternates with it);
        ``0`` leaves only EM starts.
    min_weight : float, default=0.05
        Degeneracy guard in ``[0, 1/k)``: a mean posterior mass below it is penalised as in
        :class:`~feeler.models.WindowlessClustering`.
    random_state : int, RandomState or None

    Attributes
    ----------
    coef_ : ndarray, shape (k, n_features)
        Weights in the units of ``X``: ``p(c | x) ∝ exp(coef_[c] · x + intercept_[c])``.
    intercept_ : ndarray, shape (k,)
    labels_ : ndarray, shape (n_samples,)
    objective_ : float
        Windowless ``J`` of the training posteriors (without penalties).
    n_iter_ : int
    n_features_in_ : int

    Examples
    --------
    >>> from feeler.evaluation import best_permutation_accuracy
    >>> from feeler.synth import switching_sequence
    >>> X, z = switching_sequence(n_samples=400, mean_stay=20, separation=3.0, noise=1.0,
    ...                           rng=np.random.default_rng(0))
    >>> wl = WindowlessLinear(random_state=0).fit(X)
    >>> wl.coef_.shape, bool(best_permutation_accuracy(z, wl.labels_) > 0.85)
    ((2, 2), True)
    """

    def __init__(
        self,
        n_components: int = 2,
        *,
        n_restarts: int = 5,
        max_iter: int = 200,
        alpha: float = 1e-4,
        block: int = 10,
        min_weight: float = 0.05,
        random_state=None,
    ) -> None:
        self.n_components = n_components
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.alpha = alpha
        self.block = block
        self.min_weight = min_weight
        self.random_state = random_state

    def _check_params(self) -> int:
        check_real("alpha", self.alpha, low=0.0)
        return super()._check_params()

    def fit(self, X, y=None, groups=None):
        """Fit to a time-ordered sequence (``groups``: run id per sample, as in
        :meth:`WindowlessClustering.fit`)."""
        k, Z, mask = self._prepare(X, groups)
        d = Z.shape[1]

        def thetas():
            rs = check_random_state(self.random_state)
            for kind, mu, U, w in self._starts(Z, mask, k, rs):
                cov = np.linalg.inv(np.einsum("kaj,kbj->kab", U, U))
                W0, b0 = _lda_start(mu, cov, np.maximum(w, 1e-3))
                yield kind, np.concatenate([W0.ravel(), b0])

        if k == 1:  # one class: zero weights, constant posterior
            theta, self.n_iter_ = np.zeros(d + 1), 0
        else:
            theta, self.n_iter_ = self._optimise(
                _penalised_linear, thetas(),
                (Z, mask, k, float(self.min_weight), float(self.alpha)),
                [(-MAX_WEIGHT, MAX_WEIGHT)] * (d * k + k),
            )
        W, b = theta[: d * k].reshape(d, k), theta[d * k :]
        self.coef_ = (W / self._scale[:, None]).T
        self.intercept_ = b - (self._center / self._scale) @ W
        return self._record(_posteriors(Z @ W + b), mask)

    def predict_proba(self, X) -> np.ndarray:
        """Posteriors ``softmax(coef_ · x + intercept_)``, shape (n_samples, n_components)."""
        check_is_fitted(self, "coef_")
        X = validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        return _posteriors(X.astype(np.float64) @ self.coef_.T + self.intercept_)
