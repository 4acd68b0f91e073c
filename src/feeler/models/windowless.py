"""Windowless clustering of a time-ordered sequence (Giguère & Dudek, RSS 2008; AuRo 26, 2009).

A mixture of ``k`` Gaussians is fitted not by maximum likelihood but by minimising the
*windowless* objective over the posteriors ``P[t, i] = p(c_i | x_t, θ)`` of the sequence:

``J(θ) = Σ_i [ Σ_t (P[t+1, i] − P[t, i])² ] / var_t(P[t, i])²``

Posteriors that change little from one sample to the next yet vary across the data: the
classes it finds are the ones the sequence *stays in*, which tells overlapping states apart
where EM on the pooled samples cannot (the terrain changes often, the features are noisy).

The optimiser is L-BFGS-B (:func:`scipy.optimize.minimize`) with an analytic gradient, from
``n_restarts`` starting mixtures; the lowest penalised ``J`` wins. The starts take turns: a
*temporal* start (cut each run into blocks of ``block`` samples, k-means on the block means,
each Gaussian the moments of its blocks' samples — it starts near the states the sequence
stays in), a *slow* start (k-means on the projection of the samples onto their ``k − 1``
slowest directions — slow feature analysis, the linear counterpart of ``J``: the directions
``w`` of least ``var(Δx·w) / var(x·w)``), and EM fits (sklearn
:class:`~sklearn.mixture.GaussianMixture`, k-means++ or random-from-data initialisation). EM
alone starts every restart at the likelihood optimum, which is the wrong basin exactly when
the method matters: a terrain whose samples come in two kinds (with or without a crack
impact) makes EM split the terrain, not the terrains. With many features the block means
cluster along whichever feature varies most from block to block, which need not be the
terrain (eight rod features, 0.5 s windows: the temporal start and EM land in basins of twice
the true partition's ``J``); the slow directions are the ones ``J`` rewards.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.linalg import eigh, solve_triangular
from scipy.optimize import minimize
from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.cluster import KMeans
from sklearn.mixture import GaussianMixture
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

from feeler._validation import check_bool, check_int, check_real
from feeler.errors import DataError, ParameterError

__all__ = [
    "WindowlessClustering",
    "windowless_objective",
]

logger = logging.getLogger(__name__)

#: Added to every variance in the denominator so a constant posterior gives a finite J.
VAR_EPS = 1e-12
#: Weight of the mean-posterior-mass penalty, per sample (dominates J, which is O(n)).
MASS_PENALTY = 100.0


def _pair_mask(n: int, groups) -> np.ndarray:
    """``mask[t]`` is True when ``(t, t+1)`` is a within-run pair, shape (n - 1,)."""
    if groups is None:
        return np.ones(max(n - 1, 0), dtype=bool)
    g = np.asarray(groups).ravel()
    if g.shape[0] != n:
        raise DataError(f"groups must hold one run id per sample ({n}), got {g.shape[0]}")
    return g[1:] == g[:-1]


def _objective_and_grad(P: np.ndarray, mask: np.ndarray) -> tuple[float, np.ndarray]:
    """Windowless ``J`` of posteriors ``P`` (n, k) and ``dJ/dP`` (n, k)."""
    n = P.shape[0]
    D = (P[1:] - P[:-1]) * mask[:, None]
    num = (D**2).sum(axis=0)
    dev = P - P.mean(axis=0)
    var = (dev**2).mean(axis=0) + VAR_EPS
    J = float((num / var**2).sum())
    dnum = np.zeros_like(P)
    dnum[1:] += 2 * D
    dnum[:-1] -= 2 * D
    grad = dnum / var**2 - (2 * num / var**3) * (2 * dev / n)
    return J, grad


def windowless_objective(P, groups=None) -> float:
    """The windowless objective of a sequence of posteriors.

    ``J = Σ_i [ Σ_t (P[t+1, i] − P[t, i])² ] / var_t(P[t, i])²`` with the population variance
    (``ddof=0``) over all samples; pairs ``(t, t+1)`` that cross a run boundary
    (``groups[t] != groups[t+1]``) are left out of the numerator.

    Parameters
    ----------
    P : array-like, shape (n_samples, n_components)
        Posteriors ``p(c_i | x_t)`` in time order.
    groups : array-like, shape (n_samples,), optional
        Run id of every sample.

    Returns
    -------
    float
        ``J`` (dimensionless); ``1e-12`` is added to each variance so a constant column is finite.

    Examples
    --------
    >>> round(windowless_objective([[1, 0], [1, 0], [0, 1], [0, 1]]), 6)
    32.0
    """
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[0] < 2:
        raise DataError(f"P must have shape (n_samples >= 2, n_components), got {P.shape}")
    return _objective_and_grad(P, _pair_mask(P.shape[0], groups))[0]


# -- the mixture, parametrised without constraints ------------------------------------------


class _Layout:
    """Packing of θ: means (k, d), upper-triangular precision Cholesky (log diagonal), logits."""

    def __init__(self, k: int, d: int, min_weight: float) -> None:
        self.k, self.d, self.min_weight = k, d, min_weight
        self.iu = np.triu_indices(d)
        self.diag = self.iu[0] == self.iu[1]
        self.n_tri = len(self.iu[0])
        self.size = k * d + k * self.n_tri + k

    def unpack(self, theta: np.ndarray):
        k, d = self.k, self.d
        mu = theta[: k * d].reshape(k, d)
        tri = theta[k * d : k * d + k * self.n_tri].reshape(k, self.n_tri).copy()
        tri[:, self.diag] = np.exp(tri[:, self.diag])
        U = np.zeros((k, d, d))
        U[:, self.iu[0], self.iu[1]] = tri
        a = theta[-k:]
        s = np.exp(a - a.max())
        s /= s.sum()
        w = self.min_weight + (1 - k * self.min_weight) * s
        return mu, U, w, s

    def pack(self, mu, U, w) -> np.ndarray:
        tri = U[:, self.iu[0], self.iu[1]].copy()
        tri[:, self.diag] = np.log(tri[:, self.diag])
        s = (np.asarray(w) - self.min_weight) / (1 - self.k * self.min_weight)
        a = np.log(np.clip(s, 1e-6, None))
        return np.concatenate([mu.ravel(), tri.ravel(), a - a.mean()])


def _log_resp(X, mu, U, w):
    """Log joint ``log w_c + log N(x | μ_c, (U Uᵀ)⁻¹)`` (n, k) and ``y = (x − μ) U`` (n, k, d)."""
    diff = X[:, None, :] - mu[None]
    y = np.einsum("nka,kaj->nkj", diff, U)
    logdet = np.log(np.einsum("kjj->kj", U)).sum(axis=1)
    d = X.shape[1]
    L = np.log(w) - 0.5 * d * np.log(2 * np.pi) + logdet - 0.5 * (y**2).sum(axis=2)
    return L, diff, y


def _posteriors(L):
    m = L.max(axis=1, keepdims=True)
    E = np.exp(L - m)
    return E / E.sum(axis=1, keepdims=True)


def _guarded_objective(P, mask, min_weight):
    """``J`` plus the mass guard, and its gradient w.r.t. the posteriors ``P`` (n, k).

    A mean posterior mass below ``min_weight`` costs ``MASS_PENALTY · n · Σ short²`` with
    ``short = (min_weight − mass)₊ / min_weight`` (a quadratic hinge in relative units).
    """
    n = P.shape[0]
    J, G = _objective_and_grad(P, mask)
    unit = max(min_weight, 1e-3)
    short = np.clip(min_weight - P.mean(axis=0), 0, None) / unit
    J += MASS_PENALTY * n * float((short**2).sum())
    return J, G - (2 * MASS_PENALTY * short / unit)[None, :]


def _softmax_backward(S, G):
    """Gradient through a row softmax: ``dJ/dL = S ⊙ (G − Σ_c G S)`` for ``S = softmax(L)``."""
    return S * (G - (G * S).sum(axis=1, keepdims=True))


def _penalised(theta, X, mask, layout: _Layout):
    """Penalised windowless objective and its gradient w.r.t. θ."""
    mu, U, w, s = layout.unpack(theta)
    k = layout.k
    L, diff, y = _log_resp(X, mu, U, w)
    P = _posteriors(L)
    J, G = _guarded_objective(P, mask, layout.min_weight)
    GL = _softmax_backward(P, G)
    g_mu = np.einsum("nk,nkj,kaj->ka", GL, y, U)
    g_U = -np.einsum("nk,nka,nkj->kaj", GL, diff, y)
    g_tri = g_U[:, layout.iu[0], layout.iu[1]]
    diagU = U[:, layout.iu[0], layout.iu[1]][:, layout.diag]
    gsum = GL.sum(axis=0)
    g_tri[:, layout.diag] = g_tri[:, layout.diag] * diagU + gsum[:, None]
    gw = gsum / w * (1 - k * layout.min_weight)
    g_a = s * (gw - (gw * s).sum())
    return J, np.concatenate([g_mu.ravel(), g_tri.ravel(), g_a])


def _block_start(Z, mask, k, block, seed, reg):
    """The temporal start: k-means on the means of ``block``-sample blocks within runs.

    Returns ``(means, precision Cholesky factors, weights)`` of the samples grouped by their
    block's cluster, or ``None`` when there are fewer than ``k`` blocks or a cluster has too
    few samples for a covariance (the caller falls back to an EM start).
    """
    n, d = Z.shape
    run = np.concatenate([[0], np.cumsum(~mask)])  # run index of every sample
    starts = np.flatnonzero(np.concatenate([[True], run[1:] != run[:-1]]))
    pos = np.arange(n) - np.repeat(starts, np.diff(np.append(starts, n)))
    ids = np.unique(np.stack([run, pos // block], axis=1), axis=0, return_inverse=True)[1]
    ids = ids.ravel()
    n_blocks = int(ids.max()) + 1
    if n_blocks < k:
        return None
    counts = np.bincount(ids, minlength=n_blocks)
    means = np.stack([np.bincount(ids, Z[:, j], n_blocks) for j in range(d)], axis=1)
    means /= counts[:, None]
    lab = KMeans(k, n_init=3, random_state=seed).fit_predict(means)[ids]
    return _moments(Z, lab, k, reg)


def _slow_start(Z, mask, k, seed, reg):
    """The slow start: k-means on the ``k − 1`` slowest directions of the sequence.

    The directions are the generalised eigenvectors of the covariance of within-run
    differences against the covariance of the samples (smallest eigenvalues first: slow
    feature analysis). Returns ``(means, precision Cholesky factors, weights)`` of the samples
    grouped by k-means on the projection, or ``None`` when a group has too few samples for a
    covariance.
    """
    d = Z.shape[1]
    diff = (Z[1:] - Z[:-1])[mask]
    cov = np.atleast_2d(np.cov(Z, rowvar=False, bias=True)) + reg * np.eye(d)
    cov_diff = diff.T @ diff / max(len(diff), 1) + reg * np.eye(d)
    _, vecs = eigh(cov_diff, cov)
    Y = Z @ vecs[:, : max(k - 1, 1)]
    lab = KMeans(k, n_init=3, random_state=seed).fit_predict(Y)
    return _moments(Z, lab, k, reg)


def _moments(Z, lab, k, reg):
    """Means, precision Cholesky factors and weights of the samples of each label, or
    ``None`` when a label has ``<= n_features`` samples."""
    n, d = Z.shape
    mu, U, w = np.empty((k, d)), np.empty((k, d, d)), np.empty(k)
    for c in range(k):
        Zc = Z[lab == c]
        if Zc.shape[0] <= d:
            return None
        cov = np.atleast_2d(np.cov(Zc, rowvar=False, bias=True)) + reg * np.eye(d)
        mu[c], U[c], w[c] = Zc.mean(axis=0), _precision_cholesky(cov), Zc.shape[0] / n
    return mu, U, w


def _precision_cholesky(cov):
    """Upper-triangular ``U`` with ``U Uᵀ = cov⁻¹`` (sklearn's ``precisions_cholesky_``)."""
    C = np.linalg.cholesky(cov)  # cov = C Cᵀ, so U = C⁻ᵀ
    return solve_triangular(C, np.eye(cov.shape[0]), lower=True).T


class _WindowlessBase(ClusterMixin, BaseEstimator):
    """What the windowless estimators share: parameter checks, standardisation, the starts
    and the restarts. A subclass sets ``_optimise`` arguments and its own posteriors."""

    def _check_params(self) -> int:
        k = check_int("n_components", self.n_components, low=1)
        check_int("n_restarts", self.n_restarts, low=1)
        check_int("max_iter", self.max_iter, low=1)
        if check_int("block", self.block, low=0) == 1:
            raise ParameterError("block must be 0 (no temporal start) or >= 2 samples, got 1")
        check_real("min_weight", self.min_weight, low=0.0, high=1.0 / k, high_open=True)
        return k

    def _prepare(self, X, groups):
        """Checked parameters and data: ``k``, the standardised ``Z`` and the pair mask."""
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
        return k, (X - self._center) / self._scale, mask

    def _standardise(self, X):
        check_is_fitted(self, "labels_")
        X = validate_data(self, X, reset=False, dtype=[np.float64, np.float32])
        return (X.astype(np.float64) - self._center) / self._scale

    def _starts(self, Z, mask, k, rs, reg=1e-6):
        """One starting mixture ``(kind, means, precision Cholesky factors, weights)`` per
        restart: with ``block``, the temporal start on restarts 0, 6, 12, …, the slow start on
        restarts 3, 9, 15, …; EM otherwise."""
        seeds = rs.randint(np.iinfo(np.int32).max, size=self.n_restarts)
        for r, seed in enumerate(seeds):
            kind = ("temporal", "slow")[(r // 3) % 2] if self.block and r % 3 == 0 else None
            start = None
            if kind == "temporal":
                start = _block_start(Z, mask, k, int(self.block), int(seed), reg)
            elif kind == "slow":
                start = _slow_start(Z, mask, k, int(seed), reg)
            if start is not None:
                yield kind, *start
                continue
            kind = ("k-means++", "random_from_data")[r % 2]
            gm = GaussianMixture(
                k, covariance_type="full", reg_covar=reg, init_params=kind, max_iter=50,
                random_state=int(seed),
            ).fit(Z)
            yield kind, gm.means_, gm.precisions_cholesky_.copy(), gm.weights_

    def _optimise(self, fun, starts, args, bounds):
        """L-BFGS-B from every ``(kind, theta0)``; ``(theta, n_iter)`` of the lowest value."""
        best = None
        for r, (kind, theta0) in enumerate(starts):
            res = minimize(fun, theta0, args=args, jac=True, method="L-BFGS-B", bounds=bounds,
                           options={"maxiter": int(self.max_iter)})
            f = float(res.fun) if np.isfinite(res.fun) else np.inf
            logger.debug("restart %d (%s): J=%.4g after %d iterations", r, kind, f, res.nit)
            if best is None or f < best[0]:
                best = (f, res.x, int(res.nit))
        return best[1], best[2]

    def _record(self, P, mask):
        """``objective_`` and ``labels_`` from the training posteriors ``P``."""
        self.objective_ = float(_objective_and_grad(P, mask)[0])
        self.labels_ = np.argmax(P, axis=1)
        return self

    def predict(self, X) -> np.ndarray:
        """The most probable class of every sample, shape (n_samples,)."""
        return np.argmax(self.predict_proba(X), axis=1)

    def fit_predict(self, X, y=None, groups=None) -> np.ndarray:
        """Fit, then return ``labels_``."""
        return self.fit(X, groups=groups).labels_


class WindowlessClustering(_WindowlessBase):
    """Gaussian mixture fitted by the windowless objective over a time-ordered sequence.

    Parameters
    ----------
    n_components : int, default=2
        Number of Gaussians ``k`` (classes). ``k = 1`` is accepted for completeness: the
        posterior is constant, ``J = 0``, and the one Gaussian is the sample mean and covariance.
    n_restarts : int, default=5
        EM initialisations the optimiser starts from; the lowest penalised ``J`` is kept.
    max_iter : int, default=200
        L-BFGS-B iterations per restart.
    reg_covar : float, default=1e-6
        Floor of the variances, in standardised units: the log-diagonal of every precision
        Cholesky factor is bounded by ``log(1 / sqrt(reg_covar))``.
    block : int, default=10
        Samples per block of the temporal start (restarts 0, 6, 12, …; the slow start takes
        restarts 3, 9, 15, …; see the module docstring); ``0`` leaves only EM starts.
    min_weight : float, default=0.05
        Degeneracy guard, in ``[0, 1/k)``. Mixing weights are ``min_weight + (1 − k min_weight)
        softmax(a)`` (so ``weights_ >= min_weight`` by construction), and a mean posterior mass
        below ``min_weight`` costs ``100 n Σ_i ((min_weight − mass_i)/min_weight)²`` — far more
        than ``J`` of any spread-out solution. A tiny constant in each variance keeps ``J``
        finite when a posterior column is constant.
    refit : bool, default=False
        After the windowless fit, refit every Gaussian by maximum likelihood to the samples
        its posteriors claim (one M-step: weights, means and covariances from the training
        posteriors, ``reg_covar`` added to each variance). ``J`` fixes the split but not the
        shapes (see Notes): with a few dozen samples the optimiser can leave one Gaussian a
        needle or a stripe that serves the training split and claims nothing of its own
        class a little way off it. The refit keeps the split and gives the Gaussians the
        spread of their samples, so new samples are classified by where they lie.
    random_state : int, RandomState or None
        Seeds of the EM initialisations; same value ⇒ same fit.

    Attributes
    ----------
    means_ : ndarray, shape (k, n_features)
    covariances_ : ndarray, shape (k, n_features, n_features)
        Full covariances, in the units of ``X``.
    weights_ : ndarray, shape (k,)
    labels_ : ndarray, shape (n_samples,)
    objective_ : float
        Windowless ``J`` of the training posteriors (without the penalty).
    n_iter_ : int
        L-BFGS-B iterations of the kept restart.
    n_features_in_ : int

    Notes
    -----
    ``X`` is standardised (per feature) before fitting; θ is the means, the upper-triangular
    Cholesky factors ``U`` of the precisions (``Σ⁻¹ = U Uᵀ``, sklearn's convention, diagonal as
    logs) and softmax logits of the weights. The gradient is analytic (chain rule through the
    posterior softmax), so a fit of a few thousand samples of 2–4 features takes well under a
    second per restart. ``groups`` (run ids) drop every pair ``(t, t+1)`` that crosses a run.

    ``J`` depends on θ only through the posteriors, so the weights are weakly identified and
    often sit at the ``min_weight`` floor while the means and covariances carry the split. The
    classifier is still pointwise: where EM already finds the right split (isotropic overlap)
    the two tie near the Bayes accuracy; the windowless fit wins where the pooled data mislead
    EM (e.g. a noisier nuisance feature) and the states persist in time.

    References
    ----------
    P. Giguère and G. Dudek, "Clustering sensor data for terrain identification using a
    windowless algorithm", RSS 2008; Autonomous Robots 26, 2009.

    Examples
    --------
    >>> from feeler.synth import switching_sequence
    >>> X, z = switching_sequence(n_samples=400, mean_stay=20, separation=2.0, noise=1.0,
    ...                           rng=np.random.default_rng(0))
    >>> wc = WindowlessClustering(random_state=0).fit(X)
    >>> wc.predict_proba(X).shape, bool(wc.weights_.min() >= 0.05)
    ((400, 2), True)
    """

    def __init__(
        self,
        n_components: int = 2,
        *,
        n_restarts: int = 5,
        max_iter: int = 200,
        reg_covar: float = 1e-6,
        block: int = 10,
        min_weight: float = 0.05,
        refit: bool = False,
        random_state=None,
    ) -> None:
        self.n_components = n_components
        self.n_restarts = n_restarts
        self.max_iter = max_iter
        self.reg_covar = reg_covar
        self.block = block
        self.min_weight = min_weight
        self.refit = refit
        self.random_state = random_state

    def _check_params(self):
        check_real("reg_covar", self.reg_covar, low=0.0, low_open=True)
        check_bool("refit", self.refit)
        return super()._check_params()

    def fit(self, X, y=None, groups=None):
        """Fit the mixture to a time-ordered sequence.

        Parameters
        ----------
        X : array-like, shape (n_samples, n_features)
            Feature vectors in time order (row ``t + 1`` follows row ``t``).
        y : ignored
        groups : array-like, shape (n_samples,), optional
            Run id of every sample; pairs ``(t, t+1)`` from different runs are not compared.

        Returns
        -------
        self
        """
        k, Z, mask = self._prepare(X, groups)
        if k == 1:
            return self._fit_single(Z, mask)
        d = Z.shape[1]
        layout = _Layout(k, d, float(self.min_weight))
        hi = 0.5 * np.log(1.0 / self.reg_covar)
        bounds = [(None, None)] * (k * d)
        for _ in range(k):
            bounds += [(-10.0, hi) if dg else (None, None) for dg in layout.diag]
        bounds += [(-20.0, 20.0)] * k

        def thetas():
            di = np.arange(d)
            rs = check_random_state(self.random_state)
            for kind, mu0, U0, w0 in self._starts(Z, mask, k, rs, max(self.reg_covar, 1e-6)):
                U0[:, di, di] = np.clip(U0[:, di, di], np.exp(-10.0), np.exp(hi))
                w0 = np.maximum(w0, self.min_weight + 1e-3)
                yield kind, layout.pack(mu0, U0, w0 / w0.sum())

        theta, n_iter = self._optimise(_penalised, thetas(), (Z, mask, layout), bounds)
        self._mu, self._U, self.weights_, _ = layout.unpack(theta)
        if self.refit:
            self._refit(Z)
        return self._finish(Z, mask, n_iter)

    def _refit(self, Z):
        """One M-step from the fitted posteriors (``refit``)."""
        P = self._proba(Z)
        mass = P.sum(axis=0)
        d = Z.shape[1]
        mu = (P.T @ Z) / mass[:, None]
        U = np.empty((mu.shape[0], d, d))
        for i, (m, p) in enumerate(zip(mu, P.T, strict=True)):
            D = Z - m
            cov = (p[:, None] * D).T @ D / mass[i] + self.reg_covar * np.eye(d)
            U[i] = _precision_cholesky(cov)
        self._mu, self._U, self.weights_ = mu, U, mass / mass.sum()

    def _fit_single(self, Z, mask):
        d = Z.shape[1]
        cov = np.atleast_2d(np.cov(Z, rowvar=False, bias=True)) + self.reg_covar * np.eye(d)
        U = _precision_cholesky(cov)
        self._mu, self._U, self.weights_ = np.zeros((1, d)), U[None], np.ones(1)
        return self._finish(Z, mask, 0)

    def _finish(self, Z, mask, n_iter):
        mu, U = self._mu, self._U
        self.n_iter_ = int(n_iter)
        self.means_ = mu * self._scale + self._center
        cov = np.linalg.inv(np.einsum("kaj,kbj->kab", U, U))
        self.covariances_ = cov * np.outer(self._scale, self._scale)[None]
        return self._record(self._proba(Z), mask)

    def _proba(self, Z):
        return _posteriors(_log_resp(Z, self._mu, self._U, self.weights_)[0])

    def predict_proba(self, X) -> np.ndarray:
        """Posteriors ``p(c_i | x_t, θ)``, shape (n_samples, n_components)."""
        return self._proba(self._standardise(X))
