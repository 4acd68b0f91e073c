"""Odometry between inference steps: differential motions composed exactly in SE(2).

CrunchBot's result server (TAROS 2011, §2.3) integrates the base's odometry so that each
inference step receives the motion since its own previous step. The base reports a motion
``(dx_m, dy_m, dtheta_rad)`` in its frame at the previous report; chaining them is composition
in SE(2),

``(x, y, θ) ∘ (dx, dy, dθ) = (x + cos θ dx − sin θ dy,  y + sin θ dx + cos θ dy,  θ + dθ)``,

not a sum of the components (:func:`feeler.body.compose_motion`). :class:`OdometryIntegrator`
keeps one accumulated motion per consumer, so consumers that ask at different rates each get
exactly the motion since they last asked.

>>> a = compose(np.array([1.0, 0.0, np.pi / 2]), np.array([1.0, 0.0, 0.0]))
>>> np.round(a, 12).tolist()
[1.0, 1.0, 1.570796326795]
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from feeler.body import compose_motion, wrap_angle

__all__ = ["OdometryIntegrator", "compose", "wrap_angle"]


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a ∘ b``: motion ``b`` (expressed in the frame reached by ``a``) after motion ``a``.

    :func:`feeler.body.compose_motion` as an array: shape ``(3,)``, the angle not wrapped (a
    consumer may want whole turns).
    """
    return np.array(compose_motion(a, b))


class OdometryIntegrator:
    """Accumulate differential odometry per consumer.

    Parameters
    ----------
    max_consumers : int, optional
        Most consumers tracked: a new consumer beyond it evicts the one that asked least
        recently (which, should it ask again, gets the motion since the start). None: no cap.

    Attributes
    ----------
    total : ndarray, shape (3,)
        The motion since the integrator was made.
    updates : int
        Differential motions added.
    """

    def __init__(self, max_consumers: int | None = None) -> None:
        self.total = np.zeros(3)
        self.updates = 0
        self.max_consumers = max_consumers
        self.evicted = 0
        self._since: OrderedDict[str, np.ndarray] = OrderedDict()

    def add(self, delta: np.ndarray) -> None:
        """Add one differential motion ``[dx_m, dy_m, dtheta_rad]`` (the base's previous frame)."""
        d = np.asarray(delta, dtype=float)
        self.total = compose(self.total, d)
        for k, acc in self._since.items():
            self._since[k] = compose(acc, d)
        self.updates += 1

    def take(self, consumer: str) -> np.ndarray:
        """The motion since ``consumer``'s previous call (since the start on its first call),
        expressed in the robot's frame at that previous call; resets its accumulator."""
        out = self._since.pop(consumer, self.total)
        self._since[consumer] = np.zeros(3)  # now the most recently used
        if self.max_consumers is not None and len(self._since) > self.max_consumers:
            self._since.popitem(last=False)
            self.evicted += 1
        return out.copy()

    @property
    def consumers(self) -> list[str]:
        """Consumers that have asked so far."""
        return sorted(self._since)
