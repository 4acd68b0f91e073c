"""Behaviours: contour following on a terrain boundary (Giguère & Dudek, ICRA 2009, §V).

:class:`OnlineClassifier` turns sensor streams into on/off-track decisions (one batched
``predict_proba`` per decision); :class:`ContourFollower` is the paper's controller as an
explicit state machine (:class:`FollowerState`); :class:`LapCounter` counts laps;
:func:`run_contour` closes the loop on a track and returns a :class:`ContourResult`.
"""

from feeler.control.contour import ContourFollower, FollowerConfig, FollowerState
from feeler.control.laps import LapCounter
from feeler.control.online import Decision, OnlineClassifier
from feeler.control.runner import ContourResult, RunConfig, TrackLike, run_contour

__all__ = [
    "ContourFollower",
    "ContourResult",
    "Decision",
    "FollowerConfig",
    "FollowerState",
    "LapCounter",
    "OnlineClassifier",
    "RunConfig",
    "TrackLike",
    "run_contour",
]
