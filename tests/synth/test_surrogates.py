"""Phase randomisation: same amplitude spectrum, different histogram (paper Fig. 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import stats

from feeler.errors import DataError, ParameterError
from feeler.synth import phase_randomize, rod_signal


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, st.integers(2, 257), elements=st.floats(-10, 10)),
       st.integers(0, 2**32 - 1))
def test_amplitude_spectrum_and_mean_are_kept(x, seed):
    y = phase_randomize(x, rng=seed)
    assert y.shape == x.shape
    np.testing.assert_allclose(np.abs(np.fft.rfft(y)), np.abs(np.fft.rfft(x)),
                               atol=1e-9 * max(1.0, float(np.abs(x).sum())))
    assert y.mean() == pytest.approx(x.mean(), abs=1e-9)


def test_phases_change_and_are_reproducible():
    x = np.random.default_rng(0).standard_normal(1000)
    a = phase_randomize(x, rng=1)
    assert not np.allclose(a, x)
    np.testing.assert_array_equal(a, phase_randomize(x, rng=np.random.default_rng(1)))
    assert not np.allclose(a, phase_randomize(x, rng=2))


def test_an_impulsive_signal_loses_its_heavy_tails():
    x = np.zeros(8000)
    x[::400] = 1.0  # sparse impacts: kurtosis ~ 400
    y = phase_randomize(x, rng=0)
    assert stats.kurtosis(x) > 100
    assert abs(stats.kurtosis(y)) < 5


def test_paving_surrogate_has_the_spectrum_but_not_the_histogram():
    x = rod_signal("paving", 2.0, rng=3)
    y = phase_randomize(x, rng=4)
    np.testing.assert_allclose(np.abs(np.fft.rfft(y)), np.abs(np.fft.rfft(x)), atol=1e-9)
    assert stats.kurtosis(x) > 2 * abs(stats.kurtosis(y)) + 2


def test_rows_get_independent_phases():
    x = np.tile(np.random.default_rng(0).standard_normal(64), (2, 1))
    y = phase_randomize(x, rng=0)
    assert not np.allclose(y[0], y[1])
    np.testing.assert_allclose(np.abs(np.fft.rfft(y, axis=-1)),
                               np.abs(np.fft.rfft(x, axis=-1)), atol=1e-9)


def test_bad_input_is_refused():
    with pytest.raises(DataError, match="at least 2 samples"):
        phase_randomize(np.zeros(1), rng=0)
    with pytest.raises(DataError, match="finite"):
        phase_randomize(np.array([0.0, np.nan, 1.0]), rng=0)
    with pytest.raises(ParameterError, match="rng must be"):
        phase_randomize(np.zeros(4), rng=-3)
