"""Straight drives over a sequence of surfaces: the rod signal a simulated robot records.

The learn-then-detect experiment of Giguère & Dudek (ICRA 2009, §V) drives straight over two
surfaces, turns and drives back; this is the sensor side of that drive, synthesised by
:mod:`feeler.synth` for the surface under the rod at each moment.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from feeler.signals import Recording
from feeler.synth import ROD_PRESETS, synth_rod_sequence

__all__ = ["rod_surfaces", "straight_drive"]


def rod_surfaces() -> list[str]:
    """Names of the surfaces a rod sensor can be driven over."""
    return list(ROD_PRESETS.names())


def straight_drive(
    stretches: Sequence[tuple[str, float]],
    *,
    rng: np.random.Generator,
    speed_mps: float,
    difficulty: float = 1.0,
    rate_hz: float = 4000.0,
    run_id: str = "drive",
) -> Recording:
    """The rod recording of one straight drive over ``(surface, seconds)`` stretches.

    Returns a :class:`~feeler.signals.Recording` with one label segment per stretch (see
    :func:`feeler.synth.synth_rod_sequence`).
    """
    return synth_rod_sequence(
        list(stretches), rng=rng, speed_mps=speed_mps, difficulty=difficulty, rate_hz=rate_hz,
        run_id=run_id,
    )
