"""Extended Kalman filter with a Gaussian likelihood: the baseline TAROS 2011 says fails.

The belief is one Gaussian. Predict is the linearised odometry convolution
(:func:`~feeler.localization.motion.propagate_gaussian`). Update treats each object whisker
that reports a contact *and* is expected to touch at the mean as a scalar measurement
``r = h_w(x) + ε``, ``ε ~ N(0, σ²)`` with the estimator's σ, where ``h_w`` is the exact ray-cast
distance in the tables' world and its Jacobian is taken by central differences
(``eps_m``, ``eps_rad``). Contacts that do not match at the mean cannot be linearised and are
skipped, and the texture is ignored: both are why the paper's likelihoods — non-Gaussian,
non-smooth at edges and corners — defeat it. An optional innovation gate (``gate``, a χ²
threshold per measurement) drops outliers.
"""

from __future__ import annotations

import numpy as np

from feeler._validation import check_real
from feeler.body import wrap_angle
from feeler.errors import ParameterError
from feeler.localization.base import LocalizationFilter, register
from feeler.localization.motion import MotionNoise, propagate_gaussian
from feeler.localization.tables import LikelihoodTables

__all__ = ["EKFFilter", "expected_distances"]


def expected_distances(world, layout, poses: np.ndarray, max_range_m: float) -> np.ndarray:
    """Exact distance from each object whisker's base to the first solid, ``(n, n_object)``.

    ``inf`` where nothing lies within ``max_range_m``.
    """
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    origins, _ = layout.object_rays(p)
    angles = p[:, 2, None] + layout.object_angle_rad
    d = world.ray_cast(origins.reshape(-1, 2), angles.ravel(), max_range_m=max_range_m)
    return d.reshape(p.shape[0], layout.n_object)


@register("ekf")
class EKFFilter(LocalizationFilter):
    """EKF on the contact distances (module text); needs a start pose.

    Parameters
    ----------
    tables : LikelihoodTables
        Must carry the ``world`` they were built from.
    motion : MotionNoise, optional
    eps_m, eps_rad : float
        Steps of the numerical Jacobian, m and rad (> 0).
    gate : float or None
        χ² threshold of the normalised innovation per measurement; None = no gate.

    Attributes
    ----------
    mean_, cov_ : ndarray
    n_used_ : int
        Measurements used by the latest update.
    """

    def __init__(self, tables: LikelihoodTables, motion: MotionNoise | None = None, *,
                 eps_m: float = 1e-3, eps_rad: float = 1e-3, gate: float | None = None) -> None:
        super().__init__(tables, motion)
        if tables.world is None:
            raise ParameterError("tables must carry their world for the ekf filter (ray casts)")
        self.eps = np.array([check_real("eps_m", eps_m, low=0, low_open=True),
                             check_real("eps_m", eps_m, low=0, low_open=True),
                             check_real("eps_rad", eps_rad, low=0, low_open=True)])
        self.gate = None if gate is None else check_real("gate", gate, low=0, low_open=True)
        self.n_used_ = 0

    def _reset(self, pose, cov) -> None:
        self.mean_, self.cov_ = pose, cov
        self.n_used_ = 0

    def _predict(self, delta) -> None:
        self.mean_, self.cov_ = propagate_gaussian(self.mean_, self.cov_, delta, self.motion)

    def _update(self, observation) -> None:
        t = self.tables
        t.encode(observation)  # checks the observation against the layout
        lay = t.layout
        obs = observation.distance_m
        reach = 2.0 * lay.whisker_length_m
        probe = np.vstack([self.mean_, self.mean_ + np.diag(self.eps),
                           self.mean_ - np.diag(self.eps)])
        d = expected_distances(t.world, lay, probe, reach)
        h = d[0]
        use = np.isfinite(obs) & (h <= lay.whisker_length_m)
        use &= np.isfinite(d[1:]).all(axis=0)
        self.n_used_ = 0
        if not use.any():
            return
        H = ((d[1:4, use] - d[4:7, use]) / (2.0 * self.eps[:, None])).T  # (m, 3)
        y = obs[use] - h[use]
        R = observation.distance_sigma_m**2
        P = self.cov_
        if self.gate is not None:
            s = np.einsum("ij,jk,ik->i", H, P, H) + R
            keep = y**2 / s <= self.gate
            H, y = H[keep], y[keep]
            if not len(y):
                return
        S = H @ P @ H.T + R * np.eye(len(y))
        K = np.linalg.solve(S, H @ P).T
        self.mean_ = self.mean_ + K @ y
        self.mean_[2] = wrap_angle(self.mean_[2])
        A = np.eye(3) - K @ H
        P = A @ P @ A.T + R * K @ K.T  # Joseph form
        self.cov_ = 0.5 * (P + P.T)
        self.n_used_ = len(y)

    def estimate(self) -> tuple[np.ndarray, np.ndarray]:
        self._check_started()
        return self.mean_.copy(), self.cov_.copy()
