"""The one interface every localisation filter shares, and the registry of filters by name.

A filter is built from the likelihood tables, the odometry noise and its own keyword
parameters, then driven by a loop (Gymnasium's ``reset(seed=)``, filterpy's predict/update)::

    f = FILTERS.get("foveal")(tables, MotionNoise(), n_cells=11)
    f.reset(seed=0, pose=start, cov=np.diag([0.05, 0.05, 0.1]) ** 2)
    for odometry, observation in stream:
        f.predict(odometry)          # increment [dx_m, dy_m, dtheta_rad] since the last step
        f.update(observation)        # a TactileObservation
        mean, cov = f.estimate()     # (3,), (3, 3)

``reset(seed, pose=None)`` is a **global start** (uniform over free space) for the filters that
can (``grid``, ``particle``, ``multi``); the others (``foveal``, ``ekf``, ``odometry``) raise
:class:`~feeler.errors.ParameterError`. The same seed gives the same estimates.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from feeler._registry import Registry
from feeler.body import wrap_angle
from feeler.errors import FeelerError, ParameterError
from feeler.localization.motion import MotionNoise, as_increment, as_pose
from feeler.localization.tables import LikelihoodTables

__all__ = ["DEFAULT_START_COV", "FILTERS", "LocalizationFilter", "make_filter"]

FILTERS: Registry[type[LocalizationFilter]] = Registry("filter")
"""Filters by name: ``foveal``, ``grid``, ``particle``, ``multi``, ``ekf``, ``odometry``."""

DEFAULT_START_COV = np.diag([0.1, 0.1, 0.1]) ** 2
"""Start covariance when ``reset`` gets a pose without ``cov``: 0.1 m, 0.1 m, 0.1 rad."""


class LocalizationFilter:
    """Base class: holds the tables, the motion noise and the generator; checks the inputs.

    Subclasses implement ``_reset(pose, cov)`` (``pose`` None = global start), ``_predict(delta)``,
    ``_update(observation)`` and ``estimate()``.

    Parameters
    ----------
    tables : LikelihoodTables
    motion : MotionNoise, optional
        Odometry noise (default :class:`MotionNoise()`).
    """

    name: ClassVar[str] = ""
    global_start: ClassVar[bool] = False

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None) -> None:
        if not isinstance(tables, LikelihoodTables):
            raise ParameterError(f"tables must be LikelihoodTables, got {type(tables).__name__}")
        motion = MotionNoise() if motion is None else motion
        if not isinstance(motion, MotionNoise):
            raise ParameterError(f"motion must be a MotionNoise, got {type(motion).__name__}")
        self.tables = tables
        self.motion = motion
        self.rng: np.random.Generator | None = None

    def reset(self, seed: int | None = None, *, pose: np.ndarray | None = None,
              cov: np.ndarray | None = None) -> LocalizationFilter:
        """Start again: tracked from ``pose`` (± ``cov``), or global when ``pose`` is None.

        Parameters
        ----------
        seed : int, optional
            Seeds the filter's generator (``numpy.random.default_rng(seed)``).
        pose : array_like, shape (3,), optional
            Start belief mean ``[x_m, y_m, theta_rad]``; None = uniform over free space.
        cov : array_like, shape (3, 3), optional
            Start covariance (default :data:`DEFAULT_START_COV`); only with ``pose``.
        """
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int,
                                                                                    np.integer))):
            raise ParameterError(f"seed must be an integer or None, got {seed!r}")
        if pose is None:
            if cov is not None:
                raise ParameterError("cov needs a pose: a global start has no covariance")
            if not self.global_start:
                raise ParameterError(
                    f"pose is required: the {self.name} filter is local and cannot start "
                    "uniformly over the arena"
                )
            p = None
            c = None
        else:
            p = as_pose(pose)
            p[2] = wrap_angle(p[2])
            c = DEFAULT_START_COV.copy() if cov is None else _as_cov(cov)
        self.rng = np.random.default_rng(seed)
        self._reset(p, c)
        return self

    def predict(self, odometry: np.ndarray) -> LocalizationFilter:
        """Move the belief by an odometry increment ``[dx_m, dy_m, dtheta_rad]`` (previous frame)."""
        self._check_started()
        self._predict(as_increment(odometry))
        return self

    def update(self, observation) -> LocalizationFilter:
        """Weigh the belief by the likelihood of a :class:`~feeler.body.TactileObservation`."""
        self._check_started()
        self._update(observation)
        return self

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        """Mean ``(3,)`` (heading wrapped) and covariance ``(3, 3)`` of the belief."""
        raise NotImplementedError

    # hooks
    def _reset(self, pose: np.ndarray | None, cov: np.ndarray | None) -> None:  # pragma: no cover
        raise NotImplementedError

    def _predict(self, delta: np.ndarray) -> None:  # pragma: no cover
        raise NotImplementedError

    def _update(self, observation) -> None:  # pragma: no cover
        raise NotImplementedError

    def _check_started(self) -> None:
        if self.rng is None:
            raise FeelerError(f"{type(self).__name__}: call reset() before predict/update")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(tables {self.tables.shape}, {self.motion})"


def register(name: str):
    """Class decorator: set ``cls.name`` and add the class to :data:`FILTERS`."""

    def decorator(cls: type[LocalizationFilter]) -> type[LocalizationFilter]:
        cls.name = name
        FILTERS.add(name, cls)
        return cls

    return decorator


def make_filter(name: str, tables: LikelihoodTables, motion: MotionNoise | None = None,
                **params) -> LocalizationFilter:
    """The filter registered as ``name``, built with ``(tables, motion, **params)``."""
    return FILTERS.get(name)(tables, motion, **params)


def _as_cov(cov: object, name: str = "cov") -> np.ndarray:
    c = np.array(cov, dtype=float)
    if c.shape != (3, 3) or not np.isfinite(c).all() or not np.allclose(c, c.T, atol=1e-12):
        raise ParameterError(f"{name} must be a symmetric finite 3×3 matrix, got {cov!r}")
    try:
        np.linalg.cholesky(c)
    except np.linalg.LinAlgError:
        raise ParameterError(f"{name} must be positive definite, got {cov!r}") from None
    return c


def gaussian_moments(poses: np.ndarray, weights: np.ndarray, about: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Weighted mean (circular in heading) and covariance of poses ``(n, 3)``.

    With ``about`` the covariance is the spread about that pose instead of the mean.
    """
    w = np.asarray(weights, dtype=float)
    w = w / w.sum()
    mean = np.empty(3)
    mean[:2] = w @ poses[:, :2]
    mean[2] = np.arctan2(w @ np.sin(poses[:, 2]), w @ np.cos(poses[:, 2]))
    centre = mean if about is None else about
    d = poses - centre
    d[:, 2] = wrap_angle(d[:, 2])
    cov = (d * w[:, None]).T @ d
    return mean, 0.5 * (cov + cov.T)
