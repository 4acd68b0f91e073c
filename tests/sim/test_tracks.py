"""Lap progress on a loop known only from its raster."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import DataError
from feeler.sim import RasterTrack
from feeler.world import TerrainMap


def _ring(inner: float = 15, outer: float = 25) -> TerrainMap:
    yy, xx = np.mgrid[0:60, 0:60]
    r = np.hypot(xx - 29.5, yy - 29.5)
    return TerrainMap(((r > inner) & (r < outer)).astype(int), resolution_m=0.1,
                      legend=("grass", "paving"))


def test_winding_progress_wraps_once_per_lap():
    loop = RasterTrack.from_map(_ring())
    assert loop.map.name_at(loop.start_pose[:2]) == "paving"
    np.testing.assert_allclose(loop.hole_xy, [3.0, 3.0], atol=0.06)
    assert loop.length_m == pytest.approx(2 * np.pi * 2.0, rel=0.1)  # mid-radius 2 m
    assert loop.progress_along(loop.start_pose[:2]) == pytest.approx(0.0, abs=1e-9)
    # a quarter of the way round counter-clockwise is a quarter of the lap
    a0 = np.arctan2(*(loop.start_pose[:2] - loop.hole_xy)[::-1])
    quarter = loop.hole_xy + 2.0 * np.array([np.cos(a0 + np.pi / 2), np.sin(a0 + np.pi / 2)])
    assert loop.progress_along(quarter) == pytest.approx(loop.length_m / 4)
    # the start heads counter-clockwise around the island
    d = loop.start_pose[:2] - loop.hole_xy
    tangent = np.array([np.cos(loop.start_pose[2]), np.sin(loop.start_pose[2])])
    assert d[0] * tangent[1] - d[1] * tangent[0] > 0


def test_a_clockwise_start_counts_laps_clockwise():
    ccw = RasterTrack.from_map(_ring())
    pose = ccw.start_pose.copy()
    pose[2] += np.pi
    cw = RasterTrack.from_map(_ring(), start_pose=pose)
    assert (ccw.direction, cw.direction) == (1, -1)
    a0 = np.arctan2(*(pose[:2] - cw.hole_xy)[::-1])
    quarter_cw = cw.hole_xy + 2.0 * np.array([np.cos(a0 - np.pi / 2), np.sin(a0 - np.pi / 2)])
    assert cw.progress_along(quarter_cw) == pytest.approx(cw.length_m / 4)


def test_a_map_without_a_loop_is_refused():
    ids = np.zeros((20, 20), dtype=int)
    ids[5:10, :] = 1  # a band across the map: no island inside
    with pytest.raises(DataError, match="closed loop"):
        RasterTrack.from_map(TerrainMap(ids, resolution_m=0.1, legend=("grass", "paving")))
    with pytest.raises(DataError, match="no cell of track terrain"):
        RasterTrack.from_map(TerrainMap(np.zeros((5, 5), dtype=int), resolution_m=0.1,
                                        legend=("grass", "paving")))
