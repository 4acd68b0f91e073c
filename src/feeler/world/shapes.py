"""Solid things in the world: convex :class:`Obstacle` polygons and :class:`Wall` segments.

>>> box = Obstacle.box(0.0, 0.0, 0.5, 0.5, label="crate")
>>> box.vertices.tolist()
[[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]]
>>> Wall((0.0, 0.0), (2.5, 0.0)).length_m
2.5
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from feeler.errors import ParameterError
from feeler.world.geometry import as_points, convex_orientation, polygon_edges

__all__ = ["Obstacle", "Wall"]


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A convex polygon the robot cannot enter (a box, a pillar).

    Parameters
    ----------
    vertices : array_like, shape (k, 2)
        Corners in m, ``k ≥ 3``, in either order without repeating the first; stored
        counter-clockwise as a read-only array.
    label : str
        A free-form name ("box", "crate").

    Raises
    ------
    ParameterError
        If the vertices are not finite or do not form a strictly convex polygon.
    """

    vertices: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        try:
            v = np.asarray(self.vertices, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                f"obstacle vertices must be numeric (k, 2), got {self.vertices!r}"
            ) from None
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
            raise ParameterError(f"obstacle vertices must have shape (k >= 3, 2), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise ParameterError("obstacle vertices must be finite")
        orientation = convex_orientation(v)
        if orientation == 0:
            raise ParameterError(
                f"obstacle vertices must form a strictly convex polygon, got {v.tolist()}"
            )
        object.__setattr__(self, "vertices", _readonly(v if orientation > 0 else v[::-1]))
        object.__setattr__(self, "label", str(self.label))

    @classmethod
    def box(
        cls, x_min: float, y_min: float, x_max: float, y_max: float, *, label: str = ""
    ) -> Obstacle:
        """An axis-aligned rectangle ``[x_min, x_max] × [y_min, y_max]`` (m)."""
        if not (x_max > x_min and y_max > y_min):
            raise ParameterError(
                f"box must have x_max > x_min and y_max > y_min, got x {x_min}..{x_max}, "
                f"y {y_min}..{y_max}"
            )
        v = [[x_min, y_min], [x_max, y_min], [x_max, y_max], [x_min, y_max]]
        return cls(np.array(v, dtype=float), label=label)

    @property
    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge end points ``(a, b)``, each shape ``(k, 2)``, m."""
        return polygon_edges(self.vertices)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)``, m."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))

    @property
    def centroid(self) -> np.ndarray:
        """Area centroid ``[x_m, y_m]``."""
        v, w = self.vertices, np.roll(self.vertices, -1, axis=0)
        c = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
        area = c.sum() / 2.0
        return ((v + w) * c[:, None]).sum(axis=0) / (6.0 * area)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Obstacle):
            return NotImplemented
        return self.label == other.label and np.array_equal(self.vertices, other.vertices)

    def __repr__(self) -> str:
        return f"Obstacle({self.vertices.tolist()}, label={self.label!r})"


@dataclass(frozen=True, eq=False)
class Wall:
    """A straight wall segment from ``start`` to ``end`` (m), of no thickness.

    Raises
    ------
    ParameterError
        If an end is not a finite point or both ends coincide.
    """

    start: np.ndarray
    end: np.ndarray

    def __post_init__(self) -> None:
        for name in ("start", "end"):
            p, single = as_points(getattr(self, name), f"wall {name}")
            if not single or not np.all(np.isfinite(p)):
                raise ParameterError(f"wall {name} must be a finite point [x_m, y_m], "
                                     f"got {getattr(self, name)!r}")
            object.__setattr__(self, name, _readonly(p[0]))
        if np.array_equal(self.start, self.end):
            raise ParameterError(f"wall start and end must differ, got {self.start.tolist()} twice")

    @property
    def length_m(self) -> float:
        """Length, m."""
        return float(np.linalg.norm(self.end - self.start))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Wall):
            return NotImplemented
        return np.array_equal(self.start, other.start) and np.array_equal(self.end, other.end)

    def __repr__(self) -> str:
        return f"Wall({self.start.tolist()}, {self.end.tolist()})"
