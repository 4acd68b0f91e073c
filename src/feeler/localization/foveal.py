"""The foveal grid filter of TAROS 2011 (CrunchBot): one Gaussian, refitted at the posterior mode.

Each step, exactly as the paper describes it:

1. **prior**: the previous Gaussian ``N(μ, P)`` convolved analytically with the Gaussian odometry
   transition (:func:`~feeler.localization.motion.propagate_gaussian`);
2. **fovea**: prior × likelihood evaluated on an ``n × n × n`` grid (11 in the paper) in
   *egocentric* coordinates centred on the prior mode ``μ``: ``u, v`` along and across the
   robot's heading over ``width_m`` (0.25 m) and ``φ ∈ [-half_angle, +half_angle]`` (±π/4),
   the grid pose being ``μ ⊕ (u, v, φ)``;
3. **new Gaussian**: mean = the grid posterior's **mode**; covariance = the posterior's spread
   about the mode, ``Σ_i w_i (x_i - mode)(x_i - mode)ᵀ``, plus ``extra_cov``. By default
   (``extra_cov=None``) that is :func:`quantisation_cov`: the prior's covariance ``P`` minus
   the spread of the prior alone on the same grid about its centre (eigenvalues clipped at 0)
   — the variance the grid's truncation and sampling cannot see, so a flat likelihood gives
   back ``P`` exactly. With ``covariance="fovea"`` the covariance is instead inflated to at
   least the fovea's size (``±2σ`` = the fovea's half widths), which the paper found worked as
   well.

The default fovea has the paper's fixed size. Its cells (2.5 cm, π/20 rad for 11 cells) are
coarser than a tracked belief (odometry adds about 2 mm and 6 mrad per 0.1 s step): a prior
narrower than a cell is then sampled by its centre cell alone, the spread about the mode
misses it and every update re-adds the quantisation, so the heading variance random-walks up
to the fovea's width and the mode jumps between cells. ``n_sigma`` scales the fovea to the
prior instead: each half width is ``min(paper's, n_sigma · σ)`` with ``σ`` the prior's standard
deviation along ``u``, ``v`` (egocentric) and ``θ``, so the grid always resolves the prior
(a flat likelihood then leaves the covariance as the prediction made it).

If the whole fovea lies off free space (likelihood zero everywhere) the prior is kept.

:class:`FovealFilter` runs each step as three compiled calls (prediction; posterior; fit --
:mod:`feeler.localization._fovea_kernels`); the functions here (:func:`fovea_posterior`,
:func:`fit_mode`, :func:`quantisation_cov`, :func:`inflate`, and
:func:`~feeler.localization.motion.propagate_gaussian`) are their specification, give the same
numbers to rounding, and serve the multi-hypothesis filter.
"""

from __future__ import annotations

import math

import numpy as np

from feeler._validation import check_choice, check_odd, check_real
from feeler.body import wrap_angle
from feeler.localization import _fovea_kernels as _fk
from feeler.localization import _kernels
from feeler.localization.base import LocalizationFilter, _as_cov, register
from feeler.localization.motion import MotionNoise
from feeler.localization.tables import EncodedObservation, LikelihoodTables

__all__ = ["Fovea", "FovealFilter", "fit_mode", "fovea_posterior", "inflate", "quantisation_cov"]


class Fovea:
    """The egocentric grid: offsets ``us, vs`` (m) and ``phis`` (rad), each ``(n_cells,)``."""

    def __init__(self, n_cells: int = 11, width_m: float = 0.25,
                 half_angle_rad: float = math.pi / 4, n_sigma: float | None = None) -> None:
        self.n_cells = check_odd("n_cells", n_cells, low=3)
        self.n_sigma = None if n_sigma is None else check_real("n_sigma", n_sigma, low=0,
                                                               low_open=True)
        self.width_m = check_real("width_m", width_m, low=0, low_open=True)
        self.half_angle_rad = check_real("half_angle_rad", half_angle_rad, low=0, high=math.pi,
                                         low_open=True)
        h = 0.5 * self.width_m
        self.us = np.linspace(-h, h, self.n_cells)
        self.vs = self.us.copy()
        self.phis = np.linspace(-self.half_angle_rad, self.half_angle_rad, self.n_cells)
        self.step = np.array([self.us[1] - self.us[0], self.vs[1] - self.vs[0],
                              self.phis[1] - self.phis[0]])
        self.log_cell_volume = float(np.log(self.step).sum())
        #: covariance whose ±2σ box is the fovea
        self.fovea_cov = np.diag([h / 2, h / 2, self.half_angle_rad / 2]) ** 2
        self._half = np.array([h, h, self.half_angle_rad])

    def axes(self, mean: np.ndarray, cov: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The grid used around a prior ``N(mean, cov)``: ``us, vs`` (m), ``phis`` (rad), each
        ``(n_cells,)``, and the steps ``(3,)``.

        The fixed grid, or with ``n_sigma`` half widths ``min(fixed, n_sigma · σ)`` where ``σ``
        are the prior's standard deviations along the robot's heading, across it and in
        heading.
        """
        if self.n_sigma is None:
            return self.us, self.vs, self.phis, self.step
        c, s = math.cos(mean[2]), math.sin(mean[2])
        R = np.array([[c, -s], [s, c]])
        ego = R.T @ np.asarray(cov, dtype=float)[:2, :2] @ R
        sd = np.sqrt(np.maximum([ego[0, 0], ego[1, 1], cov[2, 2]], 0.0))
        half = np.maximum(np.minimum(self._half, self.n_sigma * sd), 1e-9)
        grid = np.linspace(-1.0, 1.0, self.n_cells)
        return grid * half[0], grid * half[1], grid * half[2], 2.0 * half / (self.n_cells - 1)


def fovea_posterior(mean: np.ndarray, cov: np.ndarray, tables: LikelihoodTables,
                    enc: EncodedObservation, fovea: Fovea) -> tuple[np.ndarray, np.ndarray]:
    """Log of prior × likelihood on the fovea centred on ``mean``.

    Returns
    -------
    logpost : ndarray, shape (n, n, n)
        ``log N(x_i; mean, cov) + log L(x_i)`` over (u, v, φ), -inf off free space.
    poses : ndarray, shape (n**3, 3)
        World pose of each cell in the same (C) order, heading not wrapped.

    The grid is :meth:`Fovea.axes` for this prior.
    """
    n = fovea.n_cells
    us, vs, phis, _ = fovea.axes(mean, cov)
    pinv = np.linalg.inv(cov)
    out = np.empty((n, n, n))
    poses = np.empty((n**3, 3))
    _kernels.foveal_logpost(np.asarray(mean, dtype=float), pinv, us, vs, phis,
                            tables.origin_xy_m[0], tables.origin_xy_m[1], tables.cell_m,
                            tables.code, tables.contact, tables.distance_m, tables.log_prior,
                            enc.code_lut, enc.wpar, enc.gpar, out, poses)
    out -= 0.5 * (3 * math.log(2 * math.pi) + np.linalg.slogdet(cov)[1])
    return out, poses


def fit_mode(logpost: np.ndarray, poses: np.ndarray, extra_cov: np.ndarray,
             mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Mode, spread about the mode (+ ``extra_cov``) and log-mass of a fovea posterior.

    ``mask`` (same shape as ``logpost``) restricts the fit to some cells (a basin of one mode).
    Returns ``(mode (3,), cov (3, 3), log_mass)`` with ``log_mass = logsumexp(logpost[mask])``.
    """
    lp = logpost.ravel() if mask is None else np.where(mask, logpost, -np.inf).ravel()
    i = int(np.argmax(lp))
    mode = poses[i].copy()
    w = np.exp(lp - lp[i])
    total = w.sum()
    w /= total
    d = poses - mode  # heading offsets are the fovea's φ differences: no wrapping needed
    cov = (d * w[:, None]).T @ d + extra_cov
    mode[2] = wrap_angle(mode[2])
    return mode, 0.5 * (cov + cov.T), float(lp[i] + np.log(total))


@register("foveal")
class FovealFilter(LocalizationFilter):
    """The paper's foveal grid filter (module text).

    Parameters
    ----------
    tables : LikelihoodTables
    motion : MotionNoise, optional
    n_cells : int
        Cells per axis of the fovea, odd and >= 3 (paper: 11).
    width_m : float
        Side of the fovea in x and y, m (paper: 0.25).
    half_angle_rad : float
        Heading half-range of the fovea, rad (paper: π/4).
    extra_cov : array_like, shape (3, 3), optional
        Added to the spread about the mode. Default (None): :func:`quantisation_cov`, the
        prior's covariance minus the prior's own spread on the grid used (the part of the
        prior the grid cannot resolve), recomputed each step.
    covariance : {"spread", "fovea"}
        ``"fovea"`` inflates the covariance to at least the fovea's size.
    n_sigma : float, optional
        Scale the fovea to ``n_sigma`` prior standard deviations per axis, at most the fixed
        size (None: the paper's fixed fovea).

    Attributes
    ----------
    mean_, cov_ : ndarray
        The belief.
    last_logpost_ : ndarray, shape (n, n, n) or None
        The latest fovea posterior (for figures).
    """

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 n_cells: int = 11, width_m: float = 0.25, half_angle_rad: float = math.pi / 4,
                 extra_cov: np.ndarray | None = None, covariance: str = "spread",
                 n_sigma: float | None = None) -> None:
        super().__init__(tables, motion)
        self.fovea = Fovea(n_cells, width_m, half_angle_rad, n_sigma)
        self.extra_cov = None if extra_cov is None else _as_cov(extra_cov, "extra_cov")
        self.covariance = check_choice("covariance", covariance, ("spread", "fovea"))
        self.mean_: np.ndarray | None = None
        self.cov_: np.ndarray | None = None
        self.last_logpost_: np.ndarray | None = None
        # the compiled step's constant inputs and scratch (see _fovea_kernels)
        m, f, n = self.motion, self.fovea, self.fovea.n_cells
        self._noise = np.array([m.trans_per_m, m.lateral_per_m, m.rot_per_rad,
                                m.drift_rad_per_m, m.min_trans_m, m.min_rot_rad])
        self._grid = np.linspace(-1.0, 1.0, n)
        self._fixed = np.stack([f.us, f.vs, f.phis])
        self._extra = np.empty((0, 0)) if self.extra_cov is None else self.extra_cov
        self._floor_L = (np.linalg.cholesky(f.fovea_cov) if self.covariance == "fovea"
                         else np.empty((0, 0)))
        self._expo = np.empty((2, n**3))
        self._geo = np.empty((6, n**2))

    def _reset(self, pose, cov) -> None:
        self.mean_, self.cov_ = pose, cov
        self.last_logpost_ = None

    def _predict(self, delta) -> None:
        # propagate_gaussian, compiled
        mean, cov = np.empty(3), np.empty((3, 3))
        _fk.propagate(self.mean_, self.cov_, delta, self._noise, mean, cov)
        self.mean_, self.cov_ = mean, cov

    def _update(self, observation) -> None:
        # fovea_posterior, then fit_mode with quantisation_cov (and inflate), compiled
        t, f, n = self.tables, self.fovea, self.fovea.n_cells
        enc = t.encode(observation)
        logpost = np.empty((n, n, n))
        imax = _fk.fovea_pass(self.mean_, self.cov_, f.n_sigma or 0.0, f._half, self._grid,
                              self._fixed, t.origin_xy_m[0], t.origin_xy_m[1], t.cell_m, t.code,
                              t.contact, t.distance_m, t.log_prior, enc.code_lut, enc.wpar,
                              enc.gpar, logpost, self._expo, self._geo)
        self.last_logpost_ = logpost
        if imax < 0:  # the whole fovea off free space: keep the prior
            return
        np.exp(self._expo, out=self._expo)
        mode, cov = np.empty(3), np.empty((3, 3))
        _fk.fovea_fit(self._expo, self._geo, imax, self.cov_, self._extra, self._floor_L, mode,
                      cov)
        self.mean_, self.cov_ = mode, cov

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        return self.mean_.copy(), self.cov_.copy()


def quantisation_cov(fovea: Fovea, mean: np.ndarray, cov: np.ndarray,
                     extra_cov: np.ndarray | None = None) -> np.ndarray:
    """``extra_cov`` if given, else the part of the prior ``N(mean, cov)`` the grid cannot see.

    That is ``cov`` minus the spread of the prior alone on the grid about its centre
    (eigenvalues clipped at 0): the variance the grid's truncation and sampling lose. A flat
    likelihood then gives back ``cov`` exactly, whatever the grid.
    """
    if extra_cov is not None:
        return extra_cov
    us, vs, phis, _ = fovea.axes(mean, cov)
    P = np.asarray(cov, dtype=float)
    spread = np.empty((3, 3))
    _kernels.prior_grid_spread(float(mean[2]), np.linalg.inv(P), us, vs, phis, spread)
    missed = P - spread
    vals, vecs = np.linalg.eigh(0.5 * (missed + missed.T))
    return (vecs * np.maximum(vals, 0.0)) @ vecs.T


def inflate(cov: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """``cov`` grown so that ``cov - floor`` is positive semi-definite (eigenvalues clipped)."""
    L = np.linalg.cholesky(floor)
    Li = np.linalg.inv(L)
    vals, vecs = np.linalg.eigh(Li @ cov @ Li.T)
    out = L @ (vecs * np.maximum(vals, 1.0)) @ vecs.T @ L.T
    return 0.5 * (out + out.T)


