"""Odometry in SE(2): odometry increments, their Gaussian noise, Gaussian propagation.

The pose algebra (:func:`compose`, :func:`between`, :func:`compose_jacobians`) lives in
:mod:`feeler.body.se2` and is re-exported here. A pose is ``[x_m, y_m, theta_rad]`` in the
world frame; many poses are ``(n, 3)``. An odometry **increment**
``δ = [dx_m, dy_m, dtheta_rad]`` is the motion since the previous inference step expressed in
the robot's *previous* frame (``dx`` forward, ``dy`` to the left), so the new pose
is ``compose(pose, δ)``:

.. math::

    x' = x + \\cos θ\\,dx - \\sin θ\\,dy, \\quad
    y' = y + \\sin θ\\,dx + \\cos θ\\,dy, \\quad
    θ' = \\operatorname{wrap}(θ + dθ).

Noise model (:class:`MotionNoise`): the increment's error is Gaussian, zero mean, independent per
axis of the previous frame, with standard deviations *proportional* to the motion,

.. math::

    σ_{dx} = a_\\text{trans}\\,ℓ + s_0,\\quad σ_{dy} = a_\\text{lat}\\,ℓ + s_0,\\quad
    σ_{dθ} = a_\\text{rot}\\,|dθ| + a_\\text{drift}\\,ℓ + φ_0,

with ``ℓ = hypot(dx, dy)`` the distance travelled. Calibration (TAROS 2011: the Create's
odometry error is "< 5 % on straight lines and turns on the spot"): ``a_trans = a_rot = 0.025``
put two standard deviations at 5 % of the distance driven or the angle turned, so 95 % of
increments lie within the paper's bound; a heading drift of 0.02 rad per metre (1.1°/m) and a
lateral slip of 1 % of the distance complete the model. ``s_0 = 0.5 mm`` and ``φ_0 = 0.002 rad``
keep the covariance positive definite for a robot standing still.

The belief of a Gaussian filter is propagated by linearising the composition
(:func:`propagate_gaussian`): mean ``compose(μ, δ)``, covariance ``J P Jᵀ + G Q Gᵀ`` with
``J = ∂compose/∂pose`` and ``G = ∂compose/∂δ`` at ``(μ, δ)``.

>>> import numpy as np
>>> compose(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])).round(12).tolist()
[1.0, 1.0, 1.570796326795]
>>> between(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 1.0, np.pi / 2])).round(12).tolist()
[1.0, 0.0, 0.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from feeler._validation import check_int, check_real
from feeler.body.se2 import between, compose, compose_jacobians
from feeler.errors import ParameterError

__all__ = [
    "MotionNoise",
    "as_increment",
    "as_pose",
    "between",
    "compose",
    "compose_jacobians",
    "propagate_gaussian",
    "sample_increments",
]


def as_pose(pose: object, name: str = "pose") -> np.ndarray:
    """``pose`` as a float array of shape ``(3,)`` with finite entries, else ParameterError."""
    p = np.asarray(pose, dtype=float)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise ParameterError(f"{name} must be 3 finite numbers [x_m, y_m, theta_rad], got {pose!r}")
    return p


def as_increment(delta: object, name: str = "odometry") -> np.ndarray:
    """An odometry increment ``[dx_m, dy_m, dtheta_rad]`` as a finite ``(3,)`` float array."""
    d = np.asarray(delta, dtype=float)
    if d.shape != (3,) or not np.isfinite(d).all():
        raise ParameterError(
            f"{name} must be 3 finite numbers [dx_m, dy_m, dtheta_rad] in the robot's previous "
            f"frame, got {delta!r}"
        )
    return d


@dataclass(frozen=True)
class MotionNoise:
    """Gaussian odometry noise proportional to the distance travelled and the angle turned.

    See the module text for the formula and the calibration to the paper's < 5 %.

    Parameters
    ----------
    trans_per_m : float
        ``a_trans``: standard deviation of the forward error per metre driven (0.025: 2σ = 5 %).
    lateral_per_m : float
        ``a_lat``: standard deviation of the sideways error per metre driven.
    rot_per_rad : float
        ``a_rot``: standard deviation of the heading error per radian turned (0.025: 2σ = 5 %).
    drift_rad_per_m : float
        ``a_drift``: heading error per metre driven, rad/m.
    min_trans_m : float
        ``s_0``: floor of both translation standard deviations, m.
    min_rot_rad : float
        ``φ_0``: floor of the heading standard deviation, rad.
    """

    trans_per_m: float = 0.025
    lateral_per_m: float = 0.01
    rot_per_rad: float = 0.025
    drift_rad_per_m: float = 0.02
    min_trans_m: float = 5e-4
    min_rot_rad: float = 2e-3

    def __post_init__(self) -> None:
        for name in ("trans_per_m", "lateral_per_m", "rot_per_rad", "drift_rad_per_m"):
            check_real(name, getattr(self, name), low=0)
        check_real("min_trans_m", self.min_trans_m, low=0, low_open=True)
        check_real("min_rot_rad", self.min_rot_rad, low=0, low_open=True)

    def sigmas(self, delta: np.ndarray) -> np.ndarray:
        """Standard deviations ``[σ_dx, σ_dy, σ_dθ]`` of increments ``(..., 3)``."""
        d = np.asarray(delta, dtype=float)
        ell = np.hypot(d[..., 0], d[..., 1])
        out = np.empty(d.shape)
        out[..., 0] = self.trans_per_m * ell + self.min_trans_m
        out[..., 1] = self.lateral_per_m * ell + self.min_trans_m
        out[..., 2] = self.rot_per_rad * np.abs(d[..., 2]) + self.drift_rad_per_m * ell + (
            self.min_rot_rad
        )
        return out

    def covariance(self, delta: np.ndarray) -> np.ndarray:
        """Covariance ``Q`` (3, 3) of the increment ``delta``, in the robot's previous frame."""
        return np.diag(self.sigmas(as_increment(delta)) ** 2)


def propagate_gaussian(
    mean: np.ndarray, cov: np.ndarray, delta: np.ndarray, noise: MotionNoise
) -> tuple[np.ndarray, np.ndarray]:
    """Convolve a Gaussian pose belief with the odometry transition (linearised).

    Parameters
    ----------
    mean : ndarray, shape (3,)
        Belief mean ``μ``.
    cov : ndarray, shape (3, 3)
        Belief covariance ``P``.
    delta : ndarray, shape (3,)
        Odometry increment since the previous step.
    noise : MotionNoise
        Gives ``Q`` for the increment.

    Returns
    -------
    mean : ndarray, shape (3,)
        ``μ ⊕ δ``.
    cov : ndarray, shape (3, 3)
        ``J P Jᵀ + G Q Gᵀ`` (symmetrised).
    """
    mu = as_pose(mean, "mean")
    d = as_increment(delta)
    J, G = compose_jacobians(mu, d)
    P = J @ np.asarray(cov, dtype=float) @ J.T + G @ noise.covariance(d) @ G.T
    return compose(mu, d), 0.5 * (P + P.T)


def sample_increments(
    delta: np.ndarray, noise: MotionNoise, n: int, rng: np.random.Generator
) -> np.ndarray:
    """``n`` noisy versions of the increment ``delta``, shape ``(n, 3)``, from ``N(δ, Q(δ))``.

    Used by the particle filter; a simulator may use it to corrupt true increments.
    """
    d = as_increment(delta)
    n = check_int("n", n, low=0)
    return d + rng.standard_normal((n, 3)) * noise.sigmas(d)
