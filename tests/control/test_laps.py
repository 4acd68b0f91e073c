"""The lap detector on scripted paths."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from feeler.control import LapCounter
from feeler.errors import ParameterError


def progress(along_m: np.ndarray, length: float = 100.0, start: float = 30.0) -> np.ndarray:
    return np.mod(start + along_m, length)


def test_three_laps_forward_are_three_laps():
    laps = LapCounter(100.0, start_m=30.0)
    along = np.arange(0.0, 305.0, 2.5)
    counted = [laps.update(s) for s in progress(along)]
    assert laps.laps == 3 and sum(counted) == 3
    first = np.flatnonzero(counted)[0]
    assert along[first] == pytest.approx(100.0)  # the lap counts when the start line is passed


def test_going_back_over_the_start_counts_nothing_twice():
    laps = LapCounter(100.0, start_m=30.0)
    path = np.concatenate([np.arange(0, 105, 5.0), np.arange(105, 85, -5.0),
                           np.arange(85, 130, 5.0)])
    counted = [laps.update(s) for s in progress(path)]
    assert laps.laps == 1 and sum(counted) == 1
    assert laps.backward_m == pytest.approx(20.0)


def test_a_lap_backwards_must_be_made_good():
    laps = LapCounter(100.0, start_m=0.0)
    path = np.concatenate([np.arange(0, -150, -5.0), np.arange(-150, 95, 5.0)])
    for s in progress(path, start=0.0):
        laps.update(s)
    assert laps.laps == 0 and laps.along_m == pytest.approx(90.0)
    for s in progress(np.arange(95, 105, 5.0), start=0.0):
        laps.update(s)
    assert laps.laps == 1


@given(st.lists(st.floats(min_value=-20, max_value=40), min_size=1, max_size=200))
def test_laps_follow_the_best_progress(steps):
    along = np.cumsum(steps)
    laps = LapCounter(100.0, start_m=42.0)
    for s in progress(along, start=42.0):
        laps.update(s)
    best = max(0.0, float(np.max(along)))
    assert laps.laps == int(np.floor(best / 100.0 + 1e-12))
    assert laps.along_m == pytest.approx(along[-1], abs=1e-6)


def test_bad_length_is_refused():
    with pytest.raises(ParameterError, match="length_m must be > 0"):
        LapCounter(0.0)
