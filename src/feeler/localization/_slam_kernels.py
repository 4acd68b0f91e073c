"""Compiled loops behind :mod:`feeler.localization.slam` (the maths are in its module text).

Per-particle maps are arrays ``logmaps[i, j, t]``: the normalised log posterior of particle
``i`` that tile ``j`` has texture ``t``. Tiles are numbered ``j = row · n_cols + col`` with row 0
at the *top* (largest ``y``), as :class:`feeler.world.arena.Arena`'s ``tiles[row][col]``.
"""

from __future__ import annotations

import math

import numpy as np

from feeler._numba import compiled

__all__ = ["texture_map_update", "tile_indices"]


@compiled
def tile_indices(poses, floor_xy, x0, y0, tile_m, n_rows, n_cols, out):  # pragma: no cover
    """Fill ``out`` (n, n_floor) with the tile under each floor whisker's tip, -1 off the map.

    ``floor_xy`` (n_floor, 2) are the tips in the body frame; ``(x0, y0)`` is the map's
    lower-left corner.
    """
    for i in range(poses.shape[0]):
        c, s = math.cos(poses[i, 2]), math.sin(poses[i, 2])
        for w in range(floor_xy.shape[0]):
            x = poses[i, 0] + c * floor_xy[w, 0] - s * floor_xy[w, 1]
            y = poses[i, 1] + s * floor_xy[w, 0] + c * floor_xy[w, 1]
            fc = math.floor((x - x0) / tile_m)
            fr = math.floor((y - y0) / tile_m)
            if 0 <= fc < n_cols and 0 <= fr < n_rows:
                out[i, w] = (n_rows - 1 - int(fr)) * n_cols + int(fc)
            else:
                out[i, w] = -1


@compiled
def texture_map_update(tiles, lut, reading, logmaps, out):  # pragma: no cover - compiled
    """Add each particle's predictive texture log-likelihood to ``out`` (n,) and fold the
    reading into its map, in place.

    For floor whisker ``w`` with a reading over tile ``j`` of particle ``i``: the predictive
    term is ``log Σ_t exp(logmaps[i, j, t] + lut[w, t])`` and the tile's new log posterior
    ``logmaps[i, j, t] + lut[w, t]`` minus it. Two whiskers over one tile are folded one after
    the other (the chain rule). A tip off the map adds ``lut[w, n_tex]`` and changes nothing;
    a whisker without a reading (``reading[w]`` False) adds nothing.
    """
    n, n_floor = tiles.shape
    n_tex = logmaps.shape[2]
    buf = np.empty(n_tex)
    for i in range(n):
        total = 0.0
        for w in range(n_floor):
            if not reading[w]:
                continue
            j = tiles[i, w]
            if j < 0:
                total += lut[w, n_tex]
                continue
            top = -np.inf
            for t in range(n_tex):
                buf[t] = logmaps[i, j, t] + lut[w, t]
                if buf[t] > top:
                    top = buf[t]
            acc = 0.0
            for t in range(n_tex):
                acc += math.exp(buf[t] - top)
            lp = top + math.log(acc)
            total += lp
            for t in range(n_tex):
                logmaps[i, j, t] = buf[t] - lp
        out[i] += total
