"""Counting laps from progress along a closed track.

A track's progress (``Track.progress_along``: the arc length of the nearest centreline point,
in ``[0, length_m)``) wraps from ``length_m`` back to 0 once per lap. :class:`LapCounter`
unwraps it — a jump of more than half a lap is taken as a wrap, forwards or backwards — into
the distance driven along the track since the start, and counts a lap each time that distance
first passes another whole lap. Driving backwards over the start and forwards again therefore
counts nothing twice, and a lap driven backwards undoes nothing already counted but must be
made good before the next lap counts.

>>> laps = LapCounter(length_m=100.0, start_m=90.0)
>>> [laps.update(s) for s in (95.0, 5.0, 40.0, 70.0, 89.0, 91.0)]
[0, 0, 0, 0, 0, 1]
>>> laps.update(80.0), laps.update(95.0), laps.laps    # back over the line and on again
(0, 0, 1)
"""

from __future__ import annotations

import math

from feeler.errors import ParameterError

__all__ = ["LapCounter"]


class LapCounter:
    """Laps completed, from successive progress readings.

    Parameters
    ----------
    length_m : float
        Length of one lap (the progress's period), m.
    start_m : float
        Progress at the start line, m.

    Attributes
    ----------
    laps : int
        Laps completed.
    along_m : float
        Unwrapped progress since the start, m (negative if the robot went backwards).
    backward_m : float
        Sum of the decreases of progress, m: how far the robot drove the track backwards.
    """

    def __init__(self, length_m: float, start_m: float = 0.0) -> None:
        if not (math.isfinite(length_m) and length_m > 0):
            raise ParameterError(f"length_m must be > 0, got {length_m}")
        if not math.isfinite(start_m):
            raise ParameterError(f"start_m must be finite, got {start_m}")
        self.length_m = float(length_m)
        self.start_m = float(start_m) % self.length_m
        self.reset()

    def reset(self) -> None:
        """Back at the start line, no laps."""
        self.laps = 0
        self.along_m = 0.0
        self.backward_m = 0.0
        self._last = self.start_m

    def update(self, progress_m: float) -> int:
        """Add one progress reading; return the laps completed by it (0 or more).

        Readings must come often enough that the robot moves less than half a lap between two.
        """
        s = float(progress_m) % self.length_m
        d = s - self._last
        half = 0.5 * self.length_m
        if d > half:
            d -= self.length_m
        elif d < -half:
            d += self.length_m
        self._last = s
        self.along_m += d
        if d < 0:
            self.backward_m -= d
        done = math.floor(self.along_m / self.length_m + 1e-12)
        new = max(0, done - self.laps)
        self.laps += new
        return new
