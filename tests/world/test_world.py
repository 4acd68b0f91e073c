"""Obstacles, walls and the World's vectorised queries."""

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.world import Obstacle, TerrainMap, Wall, World


@pytest.fixture
def room() -> World:
    """A 4 m × 3 m room with a 1 m box whose lower-left corner is at (2, 1)."""
    floor = TerrainMap(np.zeros((30, 40), dtype=int), resolution_m=0.1, legend=("vinyl",))
    corners = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
    walls = [Wall(corners[i], corners[(i + 1) % 4]) for i in range(4)]
    return World(floor, obstacles=[Obstacle.box(2.0, 1.0, 3.0, 2.0)], walls=walls)


def test_obstacle_is_stored_counter_clockwise_and_validated():
    cw = Obstacle(np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]))
    assert cw.vertices.tolist() == [[1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]]
    np.testing.assert_allclose(cw.centroid, [0.5, 0.5])
    assert cw.bounds == (0.0, 1.0, 0.0, 1.0)
    with pytest.raises(ParameterError, match="strictly convex polygon"):
        Obstacle(np.array([[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [0.5, 1.0]]))
    with pytest.raises(ParameterError, match=r"shape \(k >= 3, 2\), got \(2, 2\)"):
        Obstacle(np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="x_max > x_min"):
        Obstacle.box(1.0, 0.0, 1.0, 1.0)


def test_wall_validation():
    assert Wall([0.0, 0.0], [3.0, 4.0]).length_m == 5.0
    with pytest.raises(ParameterError, match="start and end must differ"):
        Wall([1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ParameterError, match="wall end must be a finite point"):
        Wall([1.0, 1.0], [np.inf, 1.0])


def test_ray_cast_against_walls_and_box(room):
    origins = np.array([[1.0, 1.5], [1.0, 0.5], [1.0, 0.5], [2.5, 2.5], [3.5, 1.5]])
    angles = np.array([0.0, 0.0, np.pi / 2, -np.pi / 2, np.pi])
    # the box's left face, the right wall, the top wall, the box's top face, its right face
    np.testing.assert_allclose(room.ray_cast(origins, angles), [1.0, 3.0, 2.5, 0.5, 0.5])


def test_ray_cast_broadcasts_one_origin_over_many_angles(room):
    angles = np.linspace(-np.pi, np.pi, 13)
    d = room.ray_cast([0.5, 0.5], angles, max_range_m=10.0)
    assert d.shape == (13,) and np.all(np.isfinite(d))  # closed room: every ray hits
    assert d[np.argmin(np.abs(angles - np.pi / 2))] == pytest.approx(2.5)
    assert room.ray_cast([0.5, 0.5], 0.0, max_range_m=1.0)[0] == np.inf
    with pytest.raises(ParameterError, match="max_range_m must be > 0"):
        room.ray_cast([0.5, 0.5], 0.0, max_range_m=0.0)
    with pytest.raises(ParameterError, match="same n"):
        room.ray_cast(np.zeros((3, 2)), np.zeros(2))


def test_point_in_obstacle_and_index(room):
    p = np.array([[2.5, 1.5], [2.0, 1.0], [1.9, 1.5], [3.5, 2.5]])
    np.testing.assert_array_equal(room.point_in_obstacle(p), [True, True, False, False])
    np.testing.assert_array_equal(room.obstacle_index(p), [0, 0, -1, -1])
    assert room.point_in_obstacle([2.5, 1.5]) is True


def test_distance_to_solid(room):
    p = np.array([[1.0, 1.5], [0.2, 2.0], [2.5, 1.5]])
    np.testing.assert_allclose(room.distance_to_solid(p), [1.0, 0.2, 0.5])
    empty = World(room.terrain)
    assert empty.distance_to_solid([1.0, 1.0]) == np.inf
    assert empty.ray_cast([1.0, 1.0], 0.0)[0] == np.inf


def test_world_delegates_terrain_and_validates(room):
    assert room.name_at([1.0, 1.0]) == "vinyl"
    assert room.terrain_at([-1.0, 1.0]) == -1
    with pytest.raises(ParameterError, match="walls must hold Wall objects, got tuple"):
        World(room.terrain, walls=[((0, 0), (1, 0))])
    with pytest.raises(ParameterError, match="terrain must be a TerrainMap"):
        World(np.zeros((2, 2)))
