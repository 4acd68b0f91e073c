"""Full-arena histogram (grid) filter: global localisation over cells × heading bins.

The belief is a float32 histogram over the tables' grid, ``belief[k, iy, ix]`` (heading bin,
y cell, x cell), zero where the body centre is inside a solid or off the map, summing to 1.

**Predict** (odometry increment ``δ`` in the previous robot frame):

1. *translation*: each heading layer ``k`` moves by ``R(θ_k) [dx, dy]`` — the increment rotated
   into that layer's heading — in cells. To avoid the numerical diffusion of interpolating every
   step, each layer keeps a sub-cell *residual offset* ``r_k``; the layer is shifted by the
   integer part and the rest carried over (the belief of layer ``k`` sits at the cell centres plus
   ``r_k``, used by :meth:`GridFilter.estimate`);
2. *rotation*: the heading layers are rolled by ``dθ / Δθ`` bins, the fraction again carried
   as one residual ``ρ``;
3. *noise*: the odometry covariance ``Q(δ)`` — isotropically ``(Q_xx + Q_yy) / 2`` in x and
   y, ``Q_θθ`` in heading — is applied every step as a separable blur of exactly that variance
   (``wrap`` along heading): below ``s²`` = 0.25 cell² the three-tap kernel
   ``[s²/2, 1 - s², s²/2]`` (variance ``s²``; a sampled Gaussian that narrow would be rounded
   to nothing), above it :func:`scipy.ndimage.gaussian_filter1d`. ``min_var_cells2`` (cells²,
   per step) keeps a little diffusion for the quantisation even when the robot stands still.

**Update**: ``belief ← belief · L(s | cell, heading)`` with the tables' likelihood (one compiled
pass), normalised, then mixed with ``uniform_mix`` of a uniform belief over free space so that no
cell ever reaches exactly zero (robustness against a wrong observation or a kidnapping).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import correlate1d, gaussian_filter1d

from feeler._numba import compiled
from feeler._validation import check_real
from feeler.body import wrap_angle
from feeler.localization import _kernels
from feeler.localization.base import LocalizationFilter, register
from feeler.localization.motion import MotionNoise
from feeler.localization.tables import LikelihoodTables

__all__ = ["GridFilter", "blur", "shift_layers"]


@compiled
def shift_layers(belief, shifts, out):  # pragma: no cover - compiled
    """``out[k]`` = ``belief[k]`` moved by ``shifts[k] = (sx, sy)`` whole cells, zero-filled."""
    n_k, n_y, n_x = belief.shape
    for k in range(n_k):
        sx, sy = shifts[k, 0], shifts[k, 1]
        for iy in range(n_y):
            jy = iy - sy
            for ix in range(n_x):
                jx = ix - sx
                if 0 <= jy < n_y and 0 <= jx < n_x:
                    out[k, iy, ix] = belief[k, jy, jx]
                else:
                    out[k, iy, ix] = 0.0


@compiled
def _normalise_mix(belief, free, valid, scale, floor):  # pragma: no cover - compiled
    """``belief = belief · scale (+ floor on free cells)``, 0 off ``valid`` (in place)."""
    n_k, n_y, n_x = belief.shape
    for k in range(n_k):
        for iy in range(n_y):
            for ix in range(n_x):
                if free[iy, ix]:
                    b = belief[k, iy, ix] * scale + floor
                    belief[k, iy, ix] = b if b >= 1e-30 else 0.0  # no float32 subnormals
                elif valid[iy, ix]:
                    b = belief[k, iy, ix] * scale
                    belief[k, iy, ix] = b if b >= 1e-30 else 0.0  # no float32 subnormals
                else:
                    belief[k, iy, ix] = 0.0


@compiled
def _layer_moments(belief, xs, ys, out):  # pragma: no cover - compiled
    """Per heading layer: ``[Σb, Σbx, Σby, Σbx², Σby², Σbxy]`` into ``out`` (n_k, 6)."""
    n_k, n_y, n_x = belief.shape
    for k in range(n_k):
        s0 = sx = sy = sxx = syy = sxy = 0.0
        for iy in range(n_y):
            y = ys[iy]
            r0 = rx = rxx = 0.0
            for ix in range(n_x):
                b = belief[k, iy, ix]
                if b != 0.0:
                    x = xs[ix]
                    r0 += b
                    rx += b * x
                    rxx += b * x * x
            s0 += r0
            sx += rx
            sy += r0 * y
            sxx += rxx
            syy += r0 * y * y
            sxy += rx * y
        out[k, 0], out[k, 1], out[k, 2] = s0, sx, sy
        out[k, 3], out[k, 4], out[k, 5] = sxx, syy, sxy


@compiled
def _three_tap_xy(a, side, axis):  # pragma: no cover - compiled
    """In place ``a ← side·(left + right) + (1 - 2 side)·a`` along axis 1 or 2, zero outside."""
    n_k, n_y, n_x = a.shape
    centre = 1.0 - 2.0 * side
    for k in range(n_k):
        if axis == 2:
            for iy in range(n_y):
                prev = 0.0
                for ix in range(n_x):
                    cur = a[k, iy, ix]
                    nxt = a[k, iy, ix + 1] if ix + 1 < n_x else 0.0
                    a[k, iy, ix] = centre * cur + side * (prev + nxt)
                    prev = cur
        else:
            row = a[k, 0].copy()
            prev = np.zeros(n_x, dtype=a.dtype)
            for iy in range(n_y):
                for ix in range(n_x):
                    cur = row[ix]
                    nxt = a[k, iy + 1, ix] if iy + 1 < n_y else 0.0
                    a[k, iy, ix] = centre * cur + side * (prev[ix] + nxt)
                    prev[ix] = cur
                    if iy + 1 < n_y:
                        row[ix] = nxt


def blur(a: np.ndarray, var: float, axis: int, mode: str) -> None:
    """Blur ``a`` in place along ``axis`` with a kernel of variance ``var`` (cells²)."""
    if var <= 0.0:
        return
    if var < 0.25:
        if axis in (1, 2) and mode == "constant":
            _three_tap_xy(a, 0.5 * var, axis)
            return
        w = np.array([0.5 * var, 1.0 - var, 0.5 * var], dtype=a.dtype)
        correlate1d(a, w, axis=axis, mode=mode, output=a)
    else:
        gaussian_filter1d(a, math.sqrt(var), axis=axis, mode=mode, output=a)


@register("grid")
class GridFilter(LocalizationFilter):
    """Histogram filter over the whole arena (module text); can start globally.

    Parameters
    ----------
    tables : LikelihoodTables
        Its grid is the filter's grid (2 cm × 64 headings for the benchmark).
    motion : MotionNoise, optional
    uniform_mix : float
        Fraction of a uniform belief mixed in after each update, in [0, 1).
    min_var_cells2 : float
        Smallest blur variance per step in cells² (x, y) and bins² (heading), >= 0.

    Attributes
    ----------
    belief_ : ndarray of float32, shape (n_headings, n_y, n_x)
    offsets_m_ : ndarray, shape (n_headings, 2)
        Sub-cell offset of each heading layer, m.
    heading_offset_rad_ : float
        Sub-bin offset of every layer's heading, rad.
    """

    global_start = True

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 uniform_mix: float = 1e-6, min_var_cells2: float = 0.01) -> None:
        super().__init__(tables, motion)
        self.uniform_mix = check_real("uniform_mix", uniform_mix, low=0, high=1, high_open=True)
        self.min_var_cells2 = check_real("min_var_cells2", min_var_cells2, low=0)
        self.belief_: np.ndarray | None = None
        self._buf = np.empty(tables.shape, dtype=np.float32)
        self._n_free = int(tables.free.sum()) * tables.n_headings

    def _reset(self, pose, cov) -> None:
        t = self.tables
        self.offsets_m_ = np.zeros((t.n_headings, 2))
        self.heading_offset_rad_ = 0.0
        if pose is None:
            b = np.broadcast_to(t.free, t.shape).astype(np.float32)
        else:
            pinv = np.linalg.inv(cov)
            d = np.empty((*t.shape, 3))
            d[..., 0] = t.xs_m[None, None, :] - pose[0]
            d[..., 1] = t.ys_m[None, :, None] - pose[1]
            d[..., 2] = wrap_angle(t.headings_rad[:, None, None] - pose[2])
            q = np.einsum("...i,ij,...j->...", d, pinv, d)
            b = np.where(t.free, np.exp(-0.5 * (q - q[:, t.free].min())), 0.0).astype(np.float32)
            if not b.any():
                b = np.broadcast_to(t.free, t.shape).astype(np.float32)
        self.belief_ = np.ascontiguousarray(b / b.sum(dtype=np.float64), dtype=np.float32)

    def _predict(self, delta) -> None:
        t = self.tables
        th = t.headings_rad + self.heading_offset_rad_
        move = np.column_stack([np.cos(th) * delta[0] - np.sin(th) * delta[1],
                                np.sin(th) * delta[0] + np.cos(th) * delta[1]])
        r = self.offsets_m_ / t.cell_m + move / t.cell_m
        whole = np.round(r)
        self.offsets_m_ = (r - whole) * t.cell_m
        if whole.any():
            shift_layers(self.belief_, whole.astype(np.int64), self._buf)
            self.belief_, self._buf = self._buf, self.belief_
        rho = self.heading_offset_rad_ / t.heading_bin_rad + delta[2] / t.heading_bin_rad
        m = int(round(rho))
        self.heading_offset_rad_ = (rho - m) * t.heading_bin_rad
        if m:
            self.belief_ = np.roll(self.belief_, m, axis=0)
            self.offsets_m_ = np.roll(self.offsets_m_, m, axis=0)
        Q = self.motion.covariance(delta)
        var_xy = max(0.5 * (Q[0, 0] + Q[1, 1]) / t.cell_m**2, self.min_var_cells2)
        var_th = max(Q[2, 2] / t.heading_bin_rad**2, self.min_var_cells2)
        for axis, var, mode in ((1, var_xy, "constant"), (2, var_xy, "constant"),
                                (0, var_th, "wrap")):
            blur(self.belief_, var, axis, mode)

    def _update(self, observation) -> None:
        t = self.tables
        enc = t.encode(observation)
        offset = t.log_likelihood_bound(enc)
        total = _kernels.multiply_likelihood(self.belief_, t.code, t.contact, t.distance_m,
                                             t.log_prior, enc.code_lut, enc.wpar, enc.gpar, offset)
        if not (total > 0 and math.isfinite(total)):  # every cell ruled out: keep the prior
            total = float(self.belief_.sum(dtype=np.float64))
        eps = self.uniform_mix
        _normalise_mix(self.belief_, t.free, t.log_prior > -np.inf, (1.0 - eps) / total,
                       eps / self._n_free)

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        t = self.tables
        mom = np.empty((t.n_headings, 6))
        _layer_moments(self.belief_, t.xs_m, t.ys_m, mom)
        total = mom[:, 0].sum()
        m = mom[:, 0]
        ox, oy = self.offsets_m_[:, 0], self.offsets_m_[:, 1]
        sx, sy = mom[:, 1] + ox * m, mom[:, 2] + oy * m
        sxx = mom[:, 3] + 2 * ox * mom[:, 1] + ox**2 * m
        syy = mom[:, 4] + 2 * oy * mom[:, 2] + oy**2 * m
        sxy = mom[:, 5] + ox * mom[:, 2] + oy * mom[:, 1] + ox * oy * m
        th = t.headings_rad + self.heading_offset_rad_
        mean = np.array([sx.sum(), sy.sum(), math.atan2(m @ np.sin(th), m @ np.cos(th))]) / [
            total, total, 1.0]
        dth = wrap_angle(th - mean[2])
        cov = np.empty((3, 3))
        cov[0, 0] = sxx.sum() / total - mean[0] ** 2
        cov[1, 1] = syy.sum() / total - mean[1] ** 2
        cov[0, 1] = cov[1, 0] = sxy.sum() / total - mean[0] * mean[1]
        cov[2, 2] = (m @ dth**2) / total
        cov[0, 2] = cov[2, 0] = (dth @ sx) / total - mean[0] * (m @ dth) / total
        cov[1, 2] = cov[2, 1] = (dth @ sy) / total - mean[1] * (m @ dth) / total
        mean[2] = wrap_angle(mean[2])
        return mean, cov

    def heading_poses(self) -> np.ndarray:
        """Headings of the layers, including the sub-bin offset, shape (n_headings,), rad."""
        return wrap_angle(self.tables.headings_rad + self.heading_offset_rad_)
