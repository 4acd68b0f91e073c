"""The whiskered robot's body plan and observations: now :mod:`feeler.body.whiskers`.

The names stay importable from here (``from feeler.sim.tactile import CRUNCHBOT_LAYOUT``).
"""

from feeler.body.whiskers import CRUNCHBOT_LAYOUT, TactileObservation, WhiskerLayout

__all__ = ["CRUNCHBOT_LAYOUT", "TactileObservation", "WhiskerLayout"]
