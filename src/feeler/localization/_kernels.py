"""Compiled loops (numba) behind :mod:`feeler.localization.tables` and the filters.

The maths are those of :mod:`feeler.localization.likelihood` (the NumPy functions there are
the specification the tests hold these to). The tables are read through three derived arrays:

- ``free`` (here: the tables' ``log_prior[iy, ix]``): 0 where the body fits, ``log
  overlap_prob`` where it touches a solid, -inf where its centre is inside one or off the map;

- ``code[k, iy, ix]``: the floor whiskers' texture indices packed into one integer
  (``Σ_w t_w (n_textures + 1)^w``, off the map = ``n_textures``), so the texture term of an
  entry is one look-up ``code_lut[code]``;
- ``contact[k, iy, ix]``: bit ``w`` set when object whisker ``w`` should touch something.

An observation is passed *encoded*:

- ``code_lut`` (n_codes,): texture term per packed code;
- ``wpar`` (n_object, 4): per object whisker ``[has_obs, d_obs_m, c_miss, c_none]`` where
  ``c_miss`` is the term for an expected contact when none was reported and ``c_none`` the term
  when no contact is expected;
- ``gpar`` (5,): ``[log(1 - p_miss), (1 - p_out)/(σ√(2π)), p_out/L, 1/(2σ²), Σ_w c_none]``; a
  matched contact adds ``gpar[0] + log(gpar[1] exp(-(d_o - d_e)² gpar[3]) + gpar[2])``.
"""

from __future__ import annotations

import math

import numpy as np

from feeler._numba import compiled

_TINY = 1e-30
"""Belief values below this are set to 0 (float32 subnormals start at 1.2e-38)."""

__all__ = ["encode_observation", "foveal_logpost", "loglik_poses", "loglik_table", "multiply_likelihood",
           "prior_grid_spread"]


@compiled
def _entry(code, contact, distance, k, iy, ix, code_lut, wpar, gpar):  # pragma: no cover
    total = code_lut[code[k, iy, ix]]
    mask = contact[k, iy, ix]
    if mask == 0:
        return total + gpar[4]
    for w in range(wpar.shape[0]):
        if (mask >> w) & 1:
            if wpar[w, 0] > 0.5:
                z = wpar[w, 1] - distance[k, iy, ix, w]
                total += gpar[0] + math.log(gpar[1] * math.exp(-z * z * gpar[3]) + gpar[2])
            else:
                total += wpar[w, 2]
        else:
            total += wpar[w, 3]
    return total


@compiled
def loglik_table(code, contact, distance, free, code_lut, wpar, gpar, out):  # pragma: no cover
    """Fill ``out`` (n_headings, n_y, n_x) with the log-likelihood plus ``free[iy, ix]``."""
    n_k, n_y, n_x = out.shape
    for k in range(n_k):
        for iy in range(n_y):
            for ix in range(n_x):
                pen = free[iy, ix]
                if pen > -np.inf:
                    out[k, iy, ix] = pen + _entry(code, contact, distance, k, iy, ix, code_lut,
                                                  wpar, gpar)
                else:
                    out[k, iy, ix] = -np.inf


@compiled
def multiply_likelihood(belief, code, contact, distance, free, code_lut, wpar, gpar, offset
                        ):  # pragma: no cover - compiled
    """``belief *= exp(log L + free - offset)`` in place, values below ``_TINY`` flushed to 0;
    returns the new sum."""
    n_k, n_y, n_x = belief.shape
    # no contact expected on a free cell (most entries): the factor depends on the code only
    fac = np.empty(code_lut.shape[0])
    for c in range(code_lut.shape[0]):
        fac[c] = math.exp(code_lut[c] + gpar[4] - offset)
    total = 0.0
    for k in range(n_k):
        for iy in range(n_y):
            for ix in range(n_x):
                b = belief[k, iy, ix]
                if b == 0.0:
                    continue
                pen = free[iy, ix]
                if pen == 0.0 and contact[k, iy, ix] == 0:
                    b *= fac[code[k, iy, ix]]
                elif pen > -np.inf:
                    b *= math.exp(pen + _entry(code, contact, distance, k, iy, ix, code_lut, wpar,
                                               gpar) - offset)
                else:
                    b = 0.0
                if b < _TINY:  # flush: float32 subnormals are a hundred times slower
                    b = 0.0
                belief[k, iy, ix] = b
                total += b
    return total


@compiled
def _index(x, y, th, x0, y0, cell_m, n_k, n_y, n_x, free):  # pragma: no cover - compiled
    fx = math.floor((x - x0) / cell_m)
    fy = math.floor((y - y0) / cell_m)
    if not (0 <= fx < n_x and 0 <= fy < n_y):
        return -1, 0, 0
    ix, iy = int(fx), int(fy)
    if free[iy, ix] == -np.inf:
        return -1, 0, 0
    k = int(math.floor((th + math.pi) * n_k / (2.0 * math.pi) + 0.5)) % n_k
    return k, iy, ix


@compiled
def loglik_poses(poses, x0, y0, cell_m, code, contact, distance, free, code_lut, wpar, gpar, out
                 ):  # pragma: no cover - compiled
    """Fill ``out`` (n,) with the log-likelihood at each pose (nearest table entry).

    Poses off the grid or off free space get -inf.
    """
    n_k, n_y, n_x = code.shape
    for i in range(poses.shape[0]):
        k, iy, ix = _index(poses[i, 0], poses[i, 1], poses[i, 2], x0, y0, cell_m, n_k, n_y, n_x,
                           free)
        if k < 0:
            out[i] = -np.inf
        else:
            out[i] = free[iy, ix] + _entry(code, contact, distance, k, iy, ix, code_lut, wpar,
                                           gpar)


@compiled
def foveal_logpost(mu, pinv, us, vs, phis, x0, y0, cell_m, code, contact, distance, free,
                   code_lut, wpar, gpar, out, poses):  # pragma: no cover - compiled
    """Log prior × likelihood on the egocentric fovea around ``mu``.

    ``out`` (n_u, n_v, n_phi) receives ``-½ Δᵀ P⁻¹ Δ + log L`` (no normalising constant) and
    ``poses`` (n_u·n_v·n_phi, 3) the world pose of each cell, C order over (u, v, φ). The
    table look-up is :func:`_index`'s, split: one cell per ``(u, v)``, one heading bin per φ.
    """
    n_k, n_y, n_x = code.shape
    c, s = math.cos(mu[2]), math.sin(mu[2])
    n_p = phis.shape[0]
    ks = np.empty(n_p, dtype=np.int64)
    for e in range(n_p):
        ks[e] = int(math.floor((mu[2] + phis[e] + math.pi) * n_k / (2.0 * math.pi) + 0.5)) % n_k
    i = 0
    for a in range(us.shape[0]):
        for b in range(vs.shape[0]):
            dx = c * us[a] - s * vs[b]
            dy = s * us[a] + c * vs[b]
            x = mu[0] + dx
            y = mu[1] + dy
            qxy = pinv[0, 0] * dx * dx + 2.0 * pinv[0, 1] * dx * dy + pinv[1, 1] * dy * dy
            lin = 2.0 * (pinv[0, 2] * dx + pinv[1, 2] * dy)
            fx = math.floor((x - x0) / cell_m)
            fy = math.floor((y - y0) / cell_m)
            ix, iy = 0, 0
            pen = -np.inf
            if 0 <= fx < n_x and 0 <= fy < n_y:
                ix, iy = int(fx), int(fy)
                pen = free[iy, ix]
            for e in range(n_p):
                ph = phis[e]
                poses[i, 0] = x
                poses[i, 1] = y
                poses[i, 2] = mu[2] + ph
                if pen > -np.inf:
                    q = qxy + (lin + pinv[2, 2] * ph) * ph
                    out[a, b, e] = -0.5 * q + pen + _entry(
                        code, contact, distance, ks[e], iy, ix, code_lut, wpar, gpar)
                else:
                    out[a, b, e] = -np.inf
                i += 1


@compiled
def encode_observation(ll, distance, confusion, min_prob, digits, consts, sigma, lut, code_lut,
                       wpar, gpar):  # pragma: no cover - compiled
    """:meth:`LikelihoodTables.encode <feeler.localization.tables.LikelihoodTables.encode>`'s
    arrays: ``lut`` (n_floor, n_tex + 1) by :func:`~feeler.localization.likelihood.texture_log_lut`,
    ``code_lut`` (n_codes,), ``wpar`` (n_object, 4), ``gpar`` (5,) of the module text.

    ``confusion`` is the model's matrix or (0, 0) for none, ``digits`` (n_codes, n_floor) the
    texture of each floor whisker per packed code, ``consts`` ``[log p_miss, log(p_false / L),
    log(1 - p_false), log(1 - p_miss), 1 - p_outlier, p_outlier / L]`` and ``sigma`` the
    distance σ, m. Returns 0, or -1 when ``confusion`` does not match the textures.
    """
    n_floor, n_tex = ll.shape
    p = np.empty(n_tex)
    for w in range(n_floor):
        for t in range(n_tex + 1):
            lut[w, t] = 0.0
        reading = True
        for t in range(n_tex):
            if math.isnan(ll[w, t]):
                reading = False
        if not reading:
            continue
        if confusion.shape[0] > 0:
            if confusion.shape[0] != n_tex:
                return -1
            best = 0
            for t in range(1, n_tex):
                if ll[w, t] > ll[w, best]:
                    best = t
            for t in range(n_tex):
                p[t] = confusion[t, best]
        else:
            top = ll[w, 0]
            for t in range(1, n_tex):
                top = max(top, ll[w, t])
            total = 0.0
            for t in range(n_tex):
                p[t] = math.exp(ll[w, t] - top)
                total += p[t]
            for t in range(n_tex):
                p[t] /= total
        mean = 0.0
        for t in range(n_tex):
            p[t] = max(p[t], min_prob)
            lut[w, t] = math.log(p[t])
            mean += p[t]
        lut[w, n_tex] = math.log(mean / n_tex)
    for c in range(digits.shape[0]):
        total = 0.0
        for w in range(n_floor):
            total += lut[w, digits[c, w]]
        code_lut[c] = total
    none = 0.0
    for w in range(distance.shape[0]):
        has = not math.isnan(distance[w])
        wpar[w, 0] = 1.0 if has else 0.0
        wpar[w, 1] = distance[w] if has else 0.0
        wpar[w, 2] = consts[0]
        wpar[w, 3] = consts[1] if has else consts[2]
        none += wpar[w, 3]
    gpar[0] = consts[3]
    gpar[1] = consts[4] / (sigma * math.sqrt(2.0 * math.pi))
    gpar[2] = consts[5]
    gpar[3] = 0.5 / sigma**2
    gpar[4] = none
    return 0


@compiled
def prior_grid_spread(theta, pinv, us, vs, phis, out):  # pragma: no cover - compiled
    """Fill ``out`` (3, 3) with the spread about the centre of ``N(0, P)`` (``pinv = P⁻¹``)
    sampled on the fovea ``μ ⊕ (u, v, φ)`` of a prior whose heading is ``theta``."""
    c, s = math.cos(theta), math.sin(theta)
    n_u, n_v, n_p = us.shape[0], vs.shape[0], phis.shape[0]
    q = np.empty(n_u * n_v * n_p)
    d = np.empty((n_u * n_v * n_p, 3))
    i = 0
    for a in range(n_u):
        for b in range(n_v):
            dx = c * us[a] - s * vs[b]
            dy = s * us[a] + c * vs[b]
            for e in range(n_p):
                ph = phis[e]
                d[i, 0] = dx
                d[i, 1] = dy
                d[i, 2] = ph
                q[i] = (pinv[0, 0] * dx * dx + pinv[1, 1] * dy * dy + pinv[2, 2] * ph * ph
                        + 2.0 * (pinv[0, 1] * dx * dy + pinv[0, 2] * dx * ph
                                 + pinv[1, 2] * dy * ph))
                i += 1
    q0 = q.min()
    total = 0.0
    for r in range(3):
        for k in range(3):
            out[r, k] = 0.0
    for j in range(i):
        w = math.exp(-0.5 * (q[j] - q0))
        total += w
        for r in range(3):
            for k in range(3):
                out[r, k] += w * d[j, r] * d[j, k]
    for r in range(3):
        for k in range(3):
            out[r, k] /= total
