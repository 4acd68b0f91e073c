"""Poses in SE(2): angle wrapping, composition, the increment between two poses, Jacobians.

A pose is ``[x_m, y_m, theta_rad]`` in the world frame; many poses are ``(..., 3)``. A motion
**increment** ``δ = [dx_m, dy_m, dtheta_rad]`` is expressed in the frame it starts from (``dx``
forward, ``dy`` to the left), so the pose it leads to is ``pose ⊕ δ``:

.. math::

    x' = x + \\cos θ\\,dx - \\sin θ\\,dy, \\quad
    y' = y + \\sin θ\\,dx + \\cos θ\\,dy, \\quad
    θ' = θ + dθ.

Composing two increments is the same operation, so one formula serves a pose moved by odometry
(:func:`compose`, heading wrapped) and motions chained between two readings
(:func:`compose_motion`, heading not wrapped: a consumer may want whole turns). Both evaluate
the formula in the same order, :func:`compose` on arrays (NumPy), :func:`compose_motion` on
Python floats (:mod:`math`, for the inner loops of drivers and the result hub).

>>> import numpy as np
>>> compose(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0])).round(12).tolist()
[1.0, 1.0, 1.570796326795]
>>> between(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 1.0, np.pi / 2])).round(12).tolist()
[1.0, 0.0, 0.0]
>>> [round(v, 12) for v in compose_motion((1.0, 0.0, np.pi / 2), (1.0, 0.0, np.pi / 2))]
[1.0, 1.0, 3.14159265359]
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["between", "between_motion", "compose", "compose_jacobians", "compose_motion",
           "wrap_angle"]

_TWO_PI = 2.0 * math.pi


def _wrap_float(theta_rad: float) -> float:
    """:func:`wrap_angle` of one number, without conversion (for inner loops)."""
    w = (theta_rad + math.pi) % _TWO_PI - math.pi
    return -math.pi if w >= math.pi else w  # rounding can give exactly π


def wrap_angle(theta_rad: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles into ``[-π, π)``, rad.

    Parameters
    ----------
    theta_rad : float or ndarray
        Any finite angles, rad.

    Returns
    -------
    float or ndarray
        ``θ - 2πk`` in ``[-π, π)``, same shape (a Python float for a scalar).

    Examples
    --------
    >>> wrap_angle(3 * np.pi / 2)
    -1.5707963267948966
    >>> wrap_angle(np.array([np.pi, -np.pi])).tolist()
    [-3.141592653589793, -3.141592653589793]
    """
    if np.ndim(theta_rad) == 0:
        return _wrap_float(float(theta_rad))
    w = np.mod(np.asarray(theta_rad, dtype=float) + np.pi, _TWO_PI) - np.pi
    return np.where(w >= np.pi, -np.pi, w)


def _compose(x, y, th, dx, dy, dth, c, s):
    """``(x, y, θ) ⊕ (dx, dy, dθ)`` with ``c, s = cos θ, sin θ``: the one composition formula."""
    return x + c * dx - s * dy, y + s * dx + c * dy, th + dth


def _between(ax, ay, ath, bx, by, bth, c, s):
    """``a⁻¹ ⊕ b`` with ``c, s = cos θ_a, sin θ_a`` (heading difference not wrapped)."""
    ex, ey = bx - ax, by - ay
    return c * ex + s * ey, -s * ex + c * ey, bth - ath


def _on_arrays(formula, a: np.ndarray, b: np.ndarray, wrap: bool) -> np.ndarray:
    """``formula`` (:func:`_compose` or :func:`_between`) on arrays ``(..., 3)``, broadcast."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    x, y, th = formula(a[..., 0], a[..., 1], a[..., 2], b[..., 0], b[..., 1], b[..., 2],
                       np.cos(a[..., 2]), np.sin(a[..., 2]))
    out[..., 0], out[..., 1] = x, y
    out[..., 2] = wrap_angle(th) if wrap else th
    return out


def compose(pose: np.ndarray, delta: np.ndarray, *, wrap: bool = True) -> np.ndarray:
    """The pose reached from ``pose`` by the increment ``delta`` (``pose ⊕ delta``).

    Parameters
    ----------
    pose : ndarray, shape (..., 3)
        World poses ``[x_m, y_m, theta_rad]``.
    delta : ndarray, shape (..., 3)
        Increments in each pose's own frame; broadcast against ``pose``.
    wrap : bool
        Wrap the heading into ``[-π, π)`` (default).

    Returns
    -------
    ndarray, shape (..., 3)
    """
    return _on_arrays(_compose, pose, delta, wrap)


def compose_motion(
    a: tuple[float, float, float], b: tuple[float, float, float], *, wrap: bool = False
) -> tuple[float, float, float]:
    """Motion ``a`` followed by motion ``b`` (given in the frame ``a`` ends in), on floats.

    Parameters
    ----------
    a, b : (dx_m, dy_m, dtheta_rad)
        Increments (or a pose and an increment), each in the frame it starts from.
    wrap : bool
        Wrap the heading into ``[-π, π)``; by default headings add without wrapping.

    Returns
    -------
    (dx_m, dy_m, dtheta_rad)
        The total, in ``a``'s starting frame.
    """
    x, y, th = _compose(a[0], a[1], a[2], b[0], b[1], b[2], math.cos(a[2]), math.sin(a[2]))
    return (x, y, _wrap_float(float(th))) if wrap else (x, y, th)


def between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The increment from pose ``a`` to pose ``b`` in ``a``'s frame (``a⁻¹ ⊕ b``).

    ``compose(a, between(a, b))`` equals ``b`` (heading wrapped). Shapes ``(..., 3)``.
    """
    return _on_arrays(_between, a, b, True)


def between_motion(
    a: tuple[float, float, float], b: tuple[float, float, float]
) -> tuple[float, float, float]:
    """:func:`between` of two poses given as floats (:mod:`math`); heading wrapped."""
    dx, dy, dth = _between(a[0], a[1], a[2], b[0], b[1], b[2], math.cos(a[2]), math.sin(a[2]))
    return dx, dy, _wrap_float(float(dth))


def compose_jacobians(pose: np.ndarray, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Jacobians ``J = ∂(pose ⊕ δ)/∂pose`` and ``G = ∂(pose ⊕ δ)/∂δ``, each ``(3, 3)``."""
    th = float(pose[2])
    c, s = np.cos(th), np.sin(th)
    dx, dy = float(delta[0]), float(delta[1])
    J = np.array([[1.0, 0.0, -s * dx - c * dy], [0.0, 1.0, c * dx - s * dy], [0.0, 0.0, 1.0]])
    G = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return J, G
