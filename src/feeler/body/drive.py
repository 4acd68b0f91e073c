"""Differential-drive (unicycle) kinematics as pure functions: the body's motion and wheels.

A pose is ``[x_m, y_m, theta_rad]``; many poses are an array of shape ``(n, 3)``. The robot
moves at forward speed ``v`` (m/s) and turn rate ``ω`` (rad/s), both held constant over a step
of ``dt`` seconds, so it follows a circular arc (a straight line when ``ω = 0``). The arc is
integrated exactly: with ``Δθ = ω dt``, the robot ends at

.. math::

    \\begin{aligned}
    x' &= x + v\\,dt\\,\\operatorname{sinc}(Δθ/2)\\cos(θ + Δθ/2),\\\\
    y' &= y + v\\,dt\\,\\operatorname{sinc}(Δθ/2)\\sin(θ + Δθ/2),\\\\
    θ' &= \\operatorname{wrap}(θ + Δθ),
    \\end{aligned}

with :math:`\\operatorname{sinc}(u) = \\sin(u)/u` (1 at 0): the chord of the arc, of length
:math:`2 (v/ω) \\sin(Δθ/2)`, points along the mean heading. No special case is needed for
``ω = 0``.

>>> import numpy as np
>>> diff_drive_step(np.array([0.0, 0.0, 0.0]), 1.0, 0.0, 2.0).tolist()
[2.0, 0.0, 0.0]
>>> p = diff_drive_step(np.array([0.0, 0.0, 0.0]), np.pi / 2, np.pi / 2, 1.0)  # quarter circle
>>> np.round(p, 12).tolist()
[1.0, 1.0, 1.570796326795]
"""

from __future__ import annotations

import math

import numpy as np

from feeler._validation import check_real
from feeler.body.se2 import _wrap_float, wrap_angle
from feeler.errors import ParameterError

__all__ = ["diff_drive_step", "diff_drive_step_scalar", "twist_from_wheels", "wheel_speeds"]


def diff_drive_step(
    pose: np.ndarray, v_mps: np.ndarray | float, omega_radps: np.ndarray | float, dt_s: float
) -> np.ndarray:
    """Advance poses by unicycle kinematics, integrating the arc exactly.

    Parameters
    ----------
    pose : array_like, shape (3,) or (n, 3)
        ``[x_m, y_m, theta_rad]``.
    v_mps : float or array_like, shape (n,)
        Forward speed, m/s (negative drives backwards).
    omega_radps : float or array_like, shape (n,)
        Turn rate, rad/s, positive counter-clockwise (to the left).
    dt_s : float
        Step, s (> 0).

    Returns
    -------
    ndarray, shape like ``pose``
        The new poses, heading wrapped into ``[-π, π)``. The input is not modified.

    Raises
    ------
    ParameterError
        If ``pose`` has another shape or ``dt_s`` is not a positive number.
    """
    p = np.asarray(pose, dtype=float)
    if p.shape[-1:] != (3,) or p.ndim > 2:
        raise ParameterError(f"pose must have shape (3,) or (n, 3), got {p.shape}")
    check_real("dt_s", dt_s, low=0, low_open=True)
    v = np.asarray(v_mps, dtype=float)
    w = np.asarray(omega_radps, dtype=float)
    half = 0.5 * w * dt_s
    chord = v * dt_s * np.sinc(half / np.pi)  # numpy's sinc is sin(πx)/(πx)
    mid = p[..., 2] + half
    out = np.empty(np.broadcast_shapes(p.shape, (*v.shape, 1), (*w.shape, 1)))
    out[..., 0] = p[..., 0] + chord * np.cos(mid)
    out[..., 1] = p[..., 1] + chord * np.sin(mid)
    out[..., 2] = wrap_angle(p[..., 2] + 2.0 * half)
    return out


def diff_drive_step_scalar(
    x_m: float, y_m: float, theta_rad: float, v_mps: float, omega_radps: float, dt_s: float
) -> tuple[float, float, float]:
    """:func:`diff_drive_step` for one pose, on Python floats (no arrays: for inner loops).

    Returns
    -------
    (x_m, y_m, theta_rad) : tuple of float
        The same values as :func:`diff_drive_step` gives, to rounding.
    """
    half = 0.5 * omega_radps * dt_s
    s = math.sin(half) / half if half != 0.0 else 1.0
    chord = v_mps * dt_s * s
    mid = theta_rad + half
    theta = _wrap_float(theta_rad + 2.0 * half)
    return x_m + chord * math.cos(mid), y_m + chord * math.sin(mid), theta


def wheel_speeds(v_mps: float, omega_radps: float, wheel_base_m: float) -> tuple[float, float]:
    """Left and right wheel speeds, m/s, of a differential drive: ``v ∓ ω b / 2``.

    >>> [round(s, 12) for s in wheel_speeds(0.2, 1.0, 0.235)]
    [0.0825, 0.3175]
    """
    half = 0.5 * omega_radps * wheel_base_m
    return v_mps - half, v_mps + half


def twist_from_wheels(
    left_mps: float, right_mps: float, wheel_base_m: float
) -> tuple[float, float]:
    """Forward speed, m/s, and turn rate, rad/s, of wheel speeds (the inverse of
    :func:`wheel_speeds`)."""
    return 0.5 * (left_mps + right_mps), (right_mps - left_mps) / wheel_base_m
