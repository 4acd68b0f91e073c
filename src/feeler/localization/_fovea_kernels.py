"""Compiled step of the foveal filter (numba): the prediction, and the update in two passes.

The maths are those of :mod:`feeler.localization.foveal` (``Fovea.axes``,
``fovea_posterior``, ``fit_mode``, ``quantisation_cov``, ``inflate``) and of
:func:`~feeler.localization.motion.propagate_gaussian`; those NumPy functions are the
specification the tests hold these loops to. Only the order of floating-point operations
differs (results agree to rounding).

An update is three calls:

1. :func:`fovea_pass` -- the grid around the prior ``N(μ, P)``, ``P⁻¹`` and ``log det P`` by
   cofactors, the log posterior of every cell (the table look-ups hoisted: one cell index per
   ``(u, v)``, one heading bin per ``φ``), its maximum, and the exponents of the two weights the
   fit needs into ``expo`` (2, n³): row 0 ``-½ (q - min q)`` (the prior alone, ``q`` its
   quadratic form), row 1 ``log p - max log p`` (the posterior);
2. ``numpy.exp(expo, out=expo)`` -- NumPy's vectorised exponential, several times faster than
   a scalar one per cell;
3. :func:`fovea_fit` -- one pass for both weighted spreads (the posterior's about its mode,
   the prior's about the grid's centre), then the quantisation covariance (``P`` minus the
   prior's spread, eigenvalues clipped at 0), the new covariance (inflated to the fovea's when
   asked) and the log-mass.

``geo`` (6, n²) is scratch shared by the two passes: per ``(u, v)`` cell the world ``x``, ``y``
and the egocentric offsets ``dx``, ``dy`` (rows 0-3); per ``φ`` the world heading and ``φ``
(rows 4-5, first ``n`` entries).
"""

from __future__ import annotations

import math

import numpy as np

from feeler._numba import compiled
from feeler.localization._kernels import _entry

__all__ = ["fovea_fit", "fovea_pass", "propagate"]

_TWO_PI = 2.0 * math.pi


@compiled
def _wrap(theta):  # pragma: no cover - compiled
    """:func:`feeler.body.wrap_angle` of a scalar."""
    w = (theta + math.pi) % _TWO_PI - math.pi
    return -math.pi if w >= math.pi else w


@compiled
def _matmul3(a, b, out):  # pragma: no cover - compiled
    for r in range(3):
        for k in range(3):
            out[r, k] = a[r, 0] * b[0, k] + a[r, 1] * b[1, k] + a[r, 2] * b[2, k]


@compiled
def propagate(mu, P, delta, noise, mu_out, P_out):  # pragma: no cover - compiled
    """:func:`~feeler.localization.motion.propagate_gaussian` into ``mu_out`` (3,), ``P_out``
    (3, 3).

    ``noise`` (6,) is :class:`~feeler.localization.motion.MotionNoise` as ``[trans_per_m,
    lateral_per_m, rot_per_rad, drift_rad_per_m, min_trans_m, min_rot_rad]``.
    """
    c, s = math.cos(mu[2]), math.sin(mu[2])
    dx, dy, dt = delta[0], delta[1], delta[2]
    J = np.eye(3)
    J[0, 2] = -s * dx - c * dy
    J[1, 2] = c * dx - s * dy
    G = np.eye(3)
    G[0, 0], G[0, 1], G[1, 0], G[1, 1] = c, -s, s, c
    ell = math.hypot(dx, dy)
    sd = (noise[0] * ell + noise[4], noise[1] * ell + noise[4],
          noise[2] * abs(dt) + noise[3] * ell + noise[5])
    GQ = np.empty((3, 3))
    for r in range(3):
        for k in range(3):
            GQ[r, k] = G[r, k] * (sd[k] * sd[k])
    JP = np.empty((3, 3))
    _matmul3(J, P, JP)
    A = np.empty((3, 3))
    B = np.empty((3, 3))
    _matmul3(JP, J.T.copy(), A)
    _matmul3(GQ, G.T.copy(), B)
    for r in range(3):
        for k in range(3):
            P_out[r, k] = A[r, k] + B[r, k]
    for r in range(3):
        for k in range(r + 1, 3):
            m = 0.5 * (P_out[r, k] + P_out[k, r])
            P_out[r, k] = m
            P_out[k, r] = m
    mu_out[0] = mu[0] + c * dx - s * dy
    mu_out[1] = mu[1] + s * dx + c * dy
    mu_out[2] = _wrap(mu[2] + dt)


@compiled
def _inverse3(P, out):  # pragma: no cover - compiled
    """``out = P⁻¹`` by the adjugate; returns ``log |det P|``."""
    c00 = P[1, 1] * P[2, 2] - P[1, 2] * P[2, 1]
    c01 = P[1, 2] * P[2, 0] - P[1, 0] * P[2, 2]
    c02 = P[1, 0] * P[2, 1] - P[1, 1] * P[2, 0]
    det = P[0, 0] * c00 + P[0, 1] * c01 + P[0, 2] * c02
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (P[0, 2] * P[2, 1] - P[0, 1] * P[2, 2]) / det
    out[1, 1] = (P[0, 0] * P[2, 2] - P[0, 2] * P[2, 0]) / det
    out[2, 1] = (P[0, 1] * P[2, 0] - P[0, 0] * P[2, 1]) / det
    out[0, 2] = (P[0, 1] * P[1, 2] - P[0, 2] * P[1, 1]) / det
    out[1, 2] = (P[0, 2] * P[1, 0] - P[0, 0] * P[1, 2]) / det
    out[2, 2] = (P[0, 0] * P[1, 1] - P[0, 1] * P[1, 0]) / det
    return math.log(abs(det))


@compiled
def fovea_pass(mu, P, n_sigma, half, grid, fixed, x0, y0, cell_m, code, contact, distance,
               free, code_lut, wpar, gpar, logpost, expo, geo):  # pragma: no cover - compiled
    """Log posterior on the fovea around ``N(mu, P)`` and the fit's exponents.

    Parameters
    ----------
    mu, P : ndarray, shapes (3,), (3, 3)
        The prior.
    n_sigma : float
        ``Fovea.n_sigma``; <= 0 for the fixed grid ``fixed``.
    half : ndarray, shape (3,)
        The fixed grid's half widths (m, m, rad).
    grid : ndarray, shape (n,)
        ``linspace(-1, 1, n)``.
    fixed : ndarray, shape (3, n)
        The fixed grid's ``us, vs, phis``.
    logpost : ndarray, shape (n, n, n)
        Receives :func:`~feeler.localization.foveal.fovea_posterior`'s log posterior.
    expo : ndarray, shape (2, n**3)
        Receives the exponents of the module text (C order over (u, v, φ)).
    geo : ndarray, shape (6, n**2)
        Receives the geometry of the module text.

    Returns
    -------
    int
        Flat index of the posterior's mode (the first maximum), -1 when no cell is finite
        (``expo`` is then left as ``q``, ``log p``).
    """
    n = grid.shape[0]
    n_k, n_y, n_x = code.shape
    c, s = math.cos(mu[2]), math.sin(mu[2])
    us, vs, phis = np.empty(n), np.empty(n), np.empty(n)
    if n_sigma > 0.0:  # Fovea.axes: the prior's sd along u, v (egocentric) and θ
        m00 = c * P[0, 0] + s * P[1, 0]
        m01 = c * P[0, 1] + s * P[1, 1]
        m10 = -s * P[0, 0] + c * P[1, 0]
        m11 = -s * P[0, 1] + c * P[1, 1]
        var = (m00 * c + m01 * s, m10 * -s + m11 * c, P[2, 2])
        h = np.empty(3)
        for r in range(3):
            h[r] = max(min(half[r], n_sigma * math.sqrt(max(var[r], 0.0))), 1e-9)
        for j in range(n):
            us[j] = grid[j] * h[0]
            vs[j] = grid[j] * h[1]
            phis[j] = grid[j] * h[2]
    else:
        for j in range(n):
            us[j] = fixed[0, j]
            vs[j] = fixed[1, j]
            phis[j] = fixed[2, j]
    pinv = np.empty((3, 3))
    const = 0.5 * (3 * math.log(2 * math.pi) + _inverse3(P, pinv))
    p00, p01, p11 = pinv[0, 0], pinv[0, 1], pinv[1, 1]
    p02, p12, p22 = pinv[0, 2], pinv[1, 2], pinv[2, 2]
    ks = np.empty(n, dtype=np.int64)
    for e in range(n):
        th = mu[2] + phis[e]
        geo[4, e] = th
        geo[5, e] = phis[e]
        ks[e] = int(math.floor((th + math.pi) * n_k / (2.0 * math.pi) + 0.5)) % n_k
    i = 0
    imax = -1
    lpmax = -np.inf
    qmin = np.inf
    for a in range(n):
        for b in range(n):
            dx = c * us[a] - s * vs[b]
            dy = s * us[a] + c * vs[b]
            x = mu[0] + dx
            y = mu[1] + dy
            j = a * n + b
            geo[0, j] = x
            geo[1, j] = y
            geo[2, j] = dx
            geo[3, j] = dy
            qxy = p00 * dx * dx + 2.0 * p01 * dx * dy + p11 * dy * dy
            lin = 2.0 * (p02 * dx + p12 * dy)
            fx = math.floor((x - x0) / cell_m)
            fy = math.floor((y - y0) / cell_m)
            ix, iy = 0, 0
            pen = -np.inf
            if 0 <= fx < n_x and 0 <= fy < n_y:
                ix, iy = int(fx), int(fy)
                pen = free[iy, ix]
            for e in range(n):
                ph = phis[e]
                q = qxy + (lin + p22 * ph) * ph
                expo[0, i] = q
                if q < qmin:
                    qmin = q
                v = -np.inf
                if pen > -np.inf:
                    v = -0.5 * q + pen + _entry(code, contact, distance, ks[e], iy, ix,
                                                code_lut, wpar, gpar)
                    v -= const
                    if v > lpmax:
                        lpmax = v
                        imax = i
                logpost[a, b, e] = v
                expo[1, i] = v
                i += 1
    if imax >= 0:
        for j in range(i):
            expo[0, j] = -0.5 * (expo[0, j] - qmin)
            expo[1, j] = expo[1, j] - lpmax
    return imax


@compiled
def fovea_fit(expo, geo, imax, P, extra, floor_L, mode_out, cov_out):  # pragma: no cover
    """Mode, covariance and log-mass from :func:`fovea_pass`'s weights (``expo`` after ``exp``).

    Parameters
    ----------
    expo : ndarray, shape (2, n**3)
        ``exp`` of :func:`fovea_pass`'s exponents: the prior's and the posterior's weights.
    geo : ndarray, shape (6, n**2)
        :func:`fovea_pass`'s geometry.
    imax : int
        The mode's flat index.
    P : ndarray, shape (3, 3)
        The prior's covariance.
    extra : ndarray, shape (3, 3) or (0, 0)
        Added to the posterior's spread; empty: the quantisation covariance (``P`` minus the
        prior's spread on the grid, eigenvalues clipped at 0).
    floor_L : ndarray, shape (3, 3) or (0, 0)
        Cholesky factor of the floor the covariance is inflated to (``inflate``); empty: none.
    mode_out, cov_out : ndarray, shapes (3,), (3, 3)
        Receive the mode (heading wrapped) and the covariance.

    Returns
    -------
    float
        ``log Σ exp(log p - max log p)``: the log-mass less ``max log p``.
    """
    n = geo.shape[1]
    n_p = expo.shape[1] // n
    jm, em = imax // n_p, imax % n_p
    mx, my, mt = geo[0, jm], geo[1, jm], geo[4, em]
    # Σ w d dᵀ factored: the (u, v) offsets are constant along φ, so per (u, v) only the
    # sums Σ w, Σ w φ, Σ w φ² over φ (posterior: heading offsets from the mode's) are needed
    q_xx = q_xy = q_xt = q_yy = q_yt = q_tt = q_w = 0.0  # prior alone, about the centre
    p_xx = p_xy = p_xt = p_yy = p_yt = p_tt = p_w = 0.0  # posterior, about the mode
    i = 0
    for j in range(n):
        w0 = w1 = w2 = 0.0
        v0 = v1 = v2 = 0.0
        for e in range(n_p):
            wq = expo[0, i]
            ph = geo[5, e]
            w0 += wq
            w1 += wq * ph
            w2 += wq * ph * ph
            w = expo[1, i]
            et = geo[4, e] - mt
            v0 += w
            v1 += w * et
            v2 += w * et * et
            i += 1
        dx, dy = geo[2, j], geo[3, j]
        q_w += w0
        q_xx += w0 * dx * dx
        q_xy += w0 * dx * dy
        q_yy += w0 * dy * dy
        q_xt += w1 * dx
        q_yt += w1 * dy
        q_tt += w2
        ex, ey = geo[0, j] - mx, geo[1, j] - my
        p_w += v0
        p_xx += v0 * ex * ex
        p_xy += v0 * ex * ey
        p_yy += v0 * ey * ey
        p_xt += v1 * ex
        p_yt += v1 * ey
        p_tt += v2
    sq = np.array([q_xx, q_xy, q_xt, q_yy, q_yt, q_tt])
    sp = np.array([p_xx, p_xy, p_xt, p_yy, p_yt, p_tt])
    tq, tp = q_w, p_w
    idx = ((0, 1, 2), (1, 3, 4), (2, 4, 5))
    add = np.empty((3, 3))
    if extra.shape[0] == 3:
        for r in range(3):
            for k in range(3):
                add[r, k] = extra[r, k]
    else:
        missed = np.empty((3, 3))
        for r in range(3):
            for k in range(3):
                missed[r, k] = P[r, k] - sq[idx[r][k]] / tq
        vals, vecs = np.linalg.eigh(0.5 * (missed + missed.T))
        for r in range(3):
            for k in range(3):
                add[r, k] = (vecs[r, 0] * max(vals[0], 0.0) * vecs[k, 0]
                             + vecs[r, 1] * max(vals[1], 0.0) * vecs[k, 1]
                             + vecs[r, 2] * max(vals[2], 0.0) * vecs[k, 2])
    for r in range(3):
        for k in range(3):
            cov_out[r, k] = sp[idx[r][k]] / tp + add[r, k]
    for r in range(3):
        for k in range(r + 1, 3):
            m = 0.5 * (cov_out[r, k] + cov_out[k, r])
            cov_out[r, k] = m
            cov_out[k, r] = m
    if floor_L.shape[0] == 3:
        _inflate(cov_out, floor_L)
    mode_out[0] = mx
    mode_out[1] = my
    mode_out[2] = _wrap(mt)
    return math.log(tp)


@compiled
def _inflate(cov, L):  # pragma: no cover - compiled
    """:func:`~feeler.localization.foveal.inflate` in place, ``L`` the floor's Cholesky factor."""
    Li = np.linalg.inv(L)
    A = np.empty((3, 3))
    B = np.empty((3, 3))
    _matmul3(Li, cov, A)
    _matmul3(A, Li.T.copy(), B)
    vals, vecs = np.linalg.eigh(0.5 * (B + B.T))
    for r in range(3):
        for k in range(3):
            A[r, k] = (vecs[r, 0] * max(vals[0], 1.0) * vecs[k, 0]
                       + vecs[r, 1] * max(vals[1], 1.0) * vecs[k, 1]
                       + vecs[r, 2] * max(vals[2], 1.0) * vecs[k, 2])
    _matmul3(L, A, B)
    _matmul3(B, L.T.copy(), A)
    for r in range(3):
        for k in range(3):
            cov[r, k] = 0.5 * (A[r, k] + A[k, r])
