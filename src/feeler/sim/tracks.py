"""A loop track known only from its raster: progress measured by winding angle.

:class:`feeler.world.Track` knows its centreline, so progress along it is an arc length. A
map loaded from a file (:func:`feeler.world.load_map`) has only its cells. For a closed loop of
``track_terrain`` around an island of ``surround_terrain`` — the paper's layout — progress can
still be measured without a centreline: the angle of the robot seen from a point of the island
increases by exactly 2π per lap counter-clockwise (whatever the loop's shape, since the point is
inside the loop), so ``progress = length_m · (angle mod 2π) / 2π`` wraps once per lap, as the
arc length does. A loop driven clockwise (a start heading clockwise around the island) counts
the angle the other way.

>>> import numpy as np
>>> yy, xx = np.mgrid[0:60, 0:60]
>>> r = np.hypot(xx - 29.5, yy - 29.5)
>>> ids = ((r > 15) & (r < 25)).astype(int)             # a ring of paving on grass
>>> from feeler.world import TerrainMap
>>> loop = RasterTrack.from_map(TerrainMap(ids, resolution_m=0.1, legend=("grass", "paving")))
>>> bool(np.hypot(*(loop.hole_xy - 3.0)) < 0.1)       # the island's middle
True
>>> bool(loop.map.name_at(loop.start_pose[:2]) == "paving")
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from feeler.errors import DataError, ParameterError
from feeler.world import TerrainMap

__all__ = ["RasterTrack"]


@dataclass(frozen=True, eq=False)
class RasterTrack:
    """A loop of ``track_terrain`` on a terrain map, with winding-angle progress.

    Attributes
    ----------
    map : TerrainMap
    hole_xy : ndarray, shape (2,)
        A point of the island inside the loop (the island cell farthest from the track), m.
    start_pose : ndarray, shape (3,)
        By default the middle of the track on a ray from ``hole_xy``, heading counter-clockwise
        around it.
    length_m : float
        Estimated lap length: the track's area divided by its mean width across the ray, m.
    track_terrain : str
    direction : int
        +1 if the start heads counter-clockwise around the island, −1 clockwise.
    sharp_corner_xy : None
        Unknown for a raster (figures then skip their inset).
    """

    map: TerrainMap
    hole_xy: np.ndarray
    start_pose: np.ndarray
    length_m: float
    track_terrain: str = "paving"
    direction: int = 1
    sharp_corner_xy: None = None

    @classmethod
    def from_map(
        cls,
        terrain_map: TerrainMap,
        *,
        track_terrain: str = "paving",
        start_angle_rad: float | None = None,
        start_pose: np.ndarray | None = None,
    ) -> RasterTrack:
        """Find the island and a start on the loop of ``track_terrain``.

        Parameters
        ----------
        terrain_map : TerrainMap
        track_terrain : str
            The loop's terrain; every other terrain counts as off the track.
        start_angle_rad : float, optional
            Direction, seen from the island, of the ray the start lies on; default: the one of
            16 directions whose crossing of the track is narrowest (most nearly across it).
        start_pose : array_like, shape (3,), optional
            Start here instead; laps count in the direction it heads around the island.

        Raises
        ------
        DataError
            If the map has no ``track_terrain``, or it does not enclose an island that does
            not touch the map's border.
        """
        if not isinstance(terrain_map, TerrainMap):
            raise ParameterError(
                f"terrain_map must be a TerrainMap, got {type(terrain_map).__name__}"
            )
        tid = terrain_map.id_of(track_terrain)
        on = terrain_map.ids == tid
        if not on.any():
            raise DataError(f"the map has no cell of track terrain {track_terrain!r}")
        labels, n = ndimage.label(~on)
        border = set(np.unique(np.concatenate(
            [labels[0], labels[-1], labels[:, 0], labels[:, -1]])).tolist())
        inner = [k for k in range(1, n + 1) if k not in border]
        if not inner:
            raise DataError(
                f"the {track_terrain!r} cells do not form a closed loop around an island of "
                "other terrain (every other region touches the map's border); a contour track "
                "must be a loop"
            )
        sizes = ndimage.sum_labels(np.ones_like(labels), labels, inner)
        island = labels == inner[int(np.argmax(sizes))]
        dist = ndimage.distance_transform_edt(island)
        rc = np.array(np.unravel_index(int(np.argmax(dist)), dist.shape))
        hole = terrain_map.cell_to_world(rc)
        res = terrain_map.resolution_m
        angles = (np.arange(16) * np.pi / 8) if start_angle_rad is None else [start_angle_rad]
        best = None
        for a in angles:
            crossing = _crossing(terrain_map, on, hole, float(a), res)
            if crossing is not None and (best is None or crossing[1] < best[1]):
                best = (float(a), crossing[1], crossing[0])
        if best is None:
            raise DataError("no ray from the island crosses the track; is it a loop?")
        a, width, mid = best
        start = np.array([mid[0], mid[1], math.atan2(math.sin(a + math.pi / 2),
                                                     math.cos(a + math.pi / 2))])
        length = float(on.sum()) * res * res / max(width, res)
        direction = 1
        if start_pose is not None:
            start = np.asarray(start_pose, dtype=float)
            if start.shape != (3,) or not np.all(np.isfinite(start)):
                raise ParameterError(f"start_pose must be 3 finite numbers [x_m, y_m, theta_rad], "
                                     f"got {start_pose!r}")
            d = start[:2] - hole
            direction = 1 if d[0] * math.sin(start[2]) - d[1] * math.cos(start[2]) >= 0 else -1
        return cls(terrain_map, hole, start, length, track_terrain, direction)

    def progress_along(self, xy: np.ndarray) -> np.ndarray | float:
        """Winding progress of points, m: ``length_m · (±(angle − angle₀) mod 2π) / 2π``.

        ``angle₀`` is the start's angle, so the start has progress 0; the sign is
        :attr:`direction`. Shape (n,) or a float.
        """
        p = np.asarray(xy, dtype=float)
        d = p - self.hole_xy
        a0 = math.atan2(self.start_pose[1] - self.hole_xy[1], self.start_pose[0] - self.hole_xy[0])
        ang = np.mod(self.direction * (np.arctan2(d[..., 1], d[..., 0]) - a0), 2 * np.pi)
        s = self.length_m * ang / (2 * np.pi)
        return float(s) if np.ndim(s) == 0 else s


def _crossing(m: TerrainMap, on: np.ndarray, hole: np.ndarray, angle: float,
              res: float) -> tuple[np.ndarray, float] | None:
    """Midpoint and width of the first stretch of track along a ray from ``hole``."""
    reach = math.hypot(m.width_m, m.height_m)
    t = np.arange(0.0, reach, res / 2)
    pts = hole + t[:, None] * np.array([math.cos(angle), math.sin(angle)])
    ids = m.terrain_at(pts)
    inside = ids >= 0
    hit = inside & np.asarray(on[tuple(m.world_to_cell(np.where(inside[:, None], pts, hole)).T)])
    idx = np.flatnonzero(hit)
    if idx.size == 0:
        return None
    first = idx[0]
    gaps = np.flatnonzero(~hit[first:])
    last = first + (gaps[0] if gaps.size else hit.size - first) - 1
    mid = 0.5 * (pts[first] + pts[last])
    return mid, float(t[last] - t[first] + res / 2)
