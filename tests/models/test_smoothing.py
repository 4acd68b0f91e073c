"""The live causal smoother is the offline forward filter, one window at a time."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.evaluation import causal_filter
from feeler.models import CausalSmoother


def test_one_window_at_a_time_equals_the_whole_run(rng):
    P = rng.dirichlet(np.ones(3), size=50)
    prior = np.array([0.5, 0.3, 0.2])
    s = CausalSmoother(3, 0.02, prior=prior)
    stream = np.array([s.update(p) for p in P])
    np.testing.assert_array_equal(stream, causal_filter(P, 0.02, prior=prior))
    s.reset()
    np.testing.assert_array_equal(s.update(P[0]), stream[0])


def test_a_lone_doubt_is_smoothed_over_but_a_lasting_change_is_followed():
    s = CausalSmoother(2, 0.05)
    seq = [[0.9, 0.1]] * 5 + [[0.3, 0.7]] + [[0.9, 0.1]] * 2 + [[0.1, 0.9]] * 6
    labels = [int(s.update(np.array(p)).argmax()) for p in seq]
    assert labels[5] == 0 and labels[-1] == 1


def test_bad_smoother_parameters_are_refused():
    with pytest.raises(ParameterError, match="switch_rate"):
        CausalSmoother(2, 0.0)
    with pytest.raises(DataError, match="at least 2 classes"):
        CausalSmoother(1, 0.1)
    with pytest.raises(DataError, match="shape"):
        CausalSmoother(2, 0.1).update(np.ones(3) / 3)
