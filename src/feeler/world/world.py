"""The :class:`World`: a terrain map with the obstacles and walls standing on it.

>>> import numpy as np
>>> from feeler.world.terrain import TerrainMap
>>> floor = TerrainMap(np.zeros((10, 10), dtype=int), resolution_m=0.25, legend=("vinyl",))
>>> world = World(floor, walls=(Wall((2.5, 0.0), (2.5, 2.5)),))
>>> world.ray_cast(np.array([[1.0, 1.0]]), np.array([0.0]), max_range_m=5.0)
array([1.5])
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from feeler.errors import ParameterError
from feeler.world.geometry import (
    as_points,
    point_segment_distance,
    points_in_convex_polygon,
    ray_segment_distance,
)
from feeler.world.shapes import Obstacle, Wall
from feeler.world.terrain import TerrainMap

__all__ = ["World"]


@dataclass(frozen=True, eq=False)
class World:
    """Terrain, obstacles and walls: everything a simulated robot can touch.

    Parameters
    ----------
    terrain : TerrainMap
        The ground.
    obstacles : iterable of Obstacle
        Convex solids standing on the ground (their terrain is still in the map).
    walls : iterable of Wall
        Wall segments.
    """

    terrain: TerrainMap
    obstacles: tuple[Obstacle, ...] = ()
    walls: tuple[Wall, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.terrain, TerrainMap):
            raise ParameterError(f"terrain must be a TerrainMap, got {type(self.terrain).__name__}")
        object.__setattr__(self, "obstacles", _tuple_of(self.obstacles, Obstacle, "obstacles"))
        object.__setattr__(self, "walls", _tuple_of(self.walls, Wall, "walls"))

    @cached_property
    def segments(self) -> tuple[np.ndarray, np.ndarray]:
        """Every wall and obstacle edge as end points ``(a, b)``, each shape ``(m, 2)``, m."""
        a = [w.start[None, :] for w in self.walls] + [o.edges[0] for o in self.obstacles]
        b = [w.end[None, :] for w in self.walls] + [o.edges[1] for o in self.obstacles]
        if not a:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.vstack(a), np.vstack(b)

    def ray_cast(
        self, origins: np.ndarray, angles: np.ndarray | float, max_range_m: float = np.inf
    ) -> np.ndarray:
        """Distance along rays to the first wall or obstacle edge.

        Parameters
        ----------
        origins : array_like, shape (n, 2) or (2,)
            Ray origins, m. One origin is shared by all ``angles``.
        angles : array_like, shape (n,) or scalar
            Directions in the world frame, rad. One angle is shared by all origins.
        max_range_m : float
            Farther hits are ignored.

        Returns
        -------
        ndarray, shape (n,)
            Distance to the nearest hit, m; ``inf`` where nothing is within ``max_range_m``.
        """
        p, _ = as_points(origins, "origins")
        theta = np.atleast_1d(np.asarray(angles, dtype=float))
        if theta.ndim != 1:
            raise ParameterError(f"angles must be a scalar or shape (n,), got {theta.shape}")
        if not max_range_m > 0:
            raise ParameterError(f"max_range_m must be > 0, got {max_range_m}")
        try:
            p, theta = np.broadcast_arrays(p, theta[:, None])
        except ValueError:
            raise ParameterError(
                f"origins {p.shape} and angles {theta.shape} must have the same n (or one be 1)"
            ) from None
        a, b = self.segments
        return ray_segment_distance(
            np.ascontiguousarray(p), theta[:, 0], a, b, max_range_m=max_range_m
        )

    def point_in_obstacle(self, xy: np.ndarray) -> np.ndarray | bool:
        """Whether each point lies inside (or on the edge of) an obstacle; shape (n,) or a bool."""
        p, single = as_points(xy)
        inside = np.zeros(p.shape[0], dtype=bool)
        for obstacle in self.obstacles:
            x0, x1, y0, y1 = obstacle.bounds
            near = (p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)
            if np.any(near):
                inside[near] |= points_in_convex_polygon(p[near], obstacle.vertices)
        return bool(inside[0]) if single else inside

    def obstacle_index(self, xy: np.ndarray) -> np.ndarray:
        """Index into :attr:`obstacles` of the obstacle holding each point, -1 if none; (n,)."""
        p, _ = as_points(xy)
        idx = np.full(p.shape[0], -1, dtype=np.int64)
        for i, obstacle in enumerate(self.obstacles):
            free = idx < 0
            idx[free] = np.where(points_in_convex_polygon(p[free], obstacle.vertices), i, -1)
        return idx

    def distance_to_solid(self, xy: np.ndarray) -> np.ndarray | float:
        """Distance from each point to the nearest wall or obstacle edge, m; ``inf`` if none.

        Points inside an obstacle get the distance to its boundary too; combine with
        :meth:`point_in_obstacle` to tell inside from outside. A round robot of radius ``r``
        collides where ``distance_to_solid(xy) < r`` or ``point_in_obstacle(xy)``.
        """
        p, single = as_points(xy)
        a, b = self.segments
        if a.shape[0] == 0:
            d = np.full(p.shape[0], np.inf)
        else:
            d = point_segment_distance(p, a, b).min(axis=1)
        return float(d[0]) if single else d

    # terrain delegates, so a simulator needs only the world
    def terrain_at(self, xy: np.ndarray) -> np.ndarray | int:
        """See :meth:`TerrainMap.terrain_at`."""
        return self.terrain.terrain_at(xy)

    def name_at(self, xy: np.ndarray) -> np.ndarray | str:
        """See :meth:`TerrainMap.name_at`."""
        return self.terrain.name_at(xy)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, World):
            return NotImplemented
        return (
            self.terrain == other.terrain
            and self.obstacles == other.obstacles
            and self.walls == other.walls
        )

    def __repr__(self) -> str:
        return (
            f"World({self.terrain!r}, {len(self.obstacles)} obstacle(s), "
            f"{len(self.walls)} wall(s))"
        )


def _tuple_of(items: Iterable[object], kind: type, name: str) -> tuple:
    try:
        out = tuple(items)
    except TypeError:
        raise ParameterError(f"{name} must be an iterable of {kind.__name__}") from None
    for item in out:
        if not isinstance(item, kind):
            raise ParameterError(
                f"{name} must hold {kind.__name__} objects, got {type(item).__name__}"
            )
    return out
