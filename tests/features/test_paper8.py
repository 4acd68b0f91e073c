"""The paper's eight features against analytic answers, scipy and naive loops."""

import itertools

import numpy as np
import pytest
import scipy.stats
from hypothesis import given, settings
from hypothesis import strategies as st

from feeler.errors import ParameterError
from feeler.features import (
    kurtosis,
    mean,
    moment5,
    skewness,
    threshold_crossings,
    total_variation,
    upper_spectrum,
    variance,
)

N = 1000


def _sine(amplitude: float, cycles: int, n: int = N, offset: float = 0.0) -> np.ndarray:
    return offset + amplitude * np.sin(2 * np.pi * cycles * np.arange(n) / n + 0.3)


@pytest.mark.parametrize("amplitude", [0.5, 3.0])
def test_sine_moments(amplitude):
    x = _sine(amplitude, cycles=7, offset=2.0)
    assert mean(x) == pytest.approx(2.0, abs=1e-12)
    assert variance(x) == pytest.approx(amplitude**2 / 2, rel=1e-10)
    assert skewness(x) == pytest.approx(0.0, abs=1e-10)
    assert kurtosis(x) == pytest.approx(-1.5, abs=1e-10)
    assert moment5(x) == pytest.approx(0.0, abs=1e-10)


@pytest.mark.parametrize("value", [0.0, 0.1, 9.81, -3.3e-5, 1e6])
def test_constant_window_gives_zeros(value):
    x = np.full((2, 100), value)
    for f in (skewness, kurtosis, moment5, total_variation):
        np.testing.assert_array_equal(f(x), [0.0, 0.0])
    np.testing.assert_allclose(variance(x), 0.0, atol=1e-20 * max(1.0, value**2))
    np.testing.assert_allclose(upper_spectrum(x), 0.0, atol=1e-12 * max(1.0, abs(value)))
    levels = np.array([value - 1, value + 1])
    np.testing.assert_array_equal(threshold_crossings(x, thresholds=levels), [0.0, 0.0])


def test_gaussian_samples_have_no_skew_or_excess_kurtosis(rng):
    x = rng.normal(3.0, 2.0, size=200_000)
    assert skewness(x) == pytest.approx(0.0, abs=0.02)
    assert kurtosis(x) == pytest.approx(0.0, abs=0.04)
    assert moment5(x) == pytest.approx(0.0, abs=0.2)
    assert variance(x) == pytest.approx(4.0, rel=0.01)


def test_skewed_distribution_has_the_analytic_moments(rng):
    x = rng.exponential(size=400_000)  # skewness 2, excess kurtosis 6
    assert skewness(x) == pytest.approx(2.0, rel=0.05)
    assert kurtosis(x) == pytest.approx(6.0, rel=0.1)


@settings(max_examples=50, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    shape=st.sampled_from([(5,), (3, 17), (2, 3, 64)]),
    scale=st.sampled_from([1e-3, 1.0, 1e4]),
    offset=st.sampled_from([0.0, 9.81, -200.0]),
)
def test_moments_match_scipy(seed, shape, scale, offset):
    g = np.random.default_rng(seed)
    x = offset + scale * g.standard_t(4, size=shape)
    np.testing.assert_allclose(mean(x), np.mean(x, axis=-1), rtol=1e-12)
    np.testing.assert_allclose(variance(x), scipy.stats.moment(x, 2, axis=-1), rtol=1e-8)
    np.testing.assert_allclose(skewness(x), scipy.stats.skew(x, axis=-1), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(
        kurtosis(x), scipy.stats.kurtosis(x, axis=-1), rtol=1e-7, atol=1e-9
    )
    m5 = scipy.stats.moment(x, 5, axis=-1) / np.var(x, axis=-1) ** 2.5
    np.testing.assert_allclose(moment5(x), m5, rtol=1e-7, atol=1e-9)


def test_batches_equal_one_window_at_a_time(rng):
    x = rng.normal(size=(4, 3, 50))
    for f in (mean, variance, skewness, kurtosis, moment5, total_variation, upper_spectrum):
        batch = f(x)
        assert batch.shape == (4, 3)
        loop = np.array([[f(x[i, c]) for c in range(3)] for i in range(4)])
        np.testing.assert_allclose(batch, loop, rtol=1e-12)


def test_total_variation_of_a_known_sequence(rng):
    assert total_variation(np.array([0.0, 3.0, 1.0, 4.0, 1.0, 5.0])) == 15.0
    assert total_variation(np.array([2.0])) == 0.0
    x = rng.normal(size=30)
    assert total_variation(x) == pytest.approx(sum(abs(x[i] - x[i + 1]) for i in range(29)))


def _naive_crossings(x, levels):
    """Per level, the number of times [x >= L] changes between neighbouring samples."""
    total = 0
    for level in levels:
        above = [v >= level for v in x]
        total += sum(a != b for a, b in itertools.pairwise(above))
    return total


values = st.one_of(st.integers(-5, 5).map(float), st.floats(-5, 5, allow_nan=False))


@given(
    x=st.lists(values, min_size=1, max_size=40),
    levels=st.lists(values, min_size=1, max_size=12),
)
def test_threshold_crossings_equals_a_naive_count(x, levels):
    got = threshold_crossings(np.array(x), thresholds=np.array(levels))
    assert got == _naive_crossings(x, levels)


def test_threshold_crossings_examples():
    levels = np.array([0.5, 1.5])
    assert threshold_crossings(np.array([0.0, 2.0, 0.0]), thresholds=levels) == 4.0
    assert threshold_crossings(np.array([0.0, 1.0, 0.0]), thresholds=levels) == 2.0
    # touching a level counts as reaching it
    assert threshold_crossings(np.array([0.0, 0.5, 0.0]), thresholds=levels) == 2.0
    # unsorted levels give the same count; batches are per window
    x = np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(threshold_crossings(x, thresholds=levels[::-1]), [4.0, 0.0])
    with pytest.raises(ParameterError, match="at least one level"):
        threshold_crossings(x, thresholds=np.array([]))


def test_upper_spectrum_of_low_and_high_sines():
    n = 256  # 129 one-sided bins; the upper half starts at bin 64
    low = _sine(1.0, cycles=5, n=n)
    high = _sine(1.0, cycles=100, n=n)
    assert upper_spectrum(low) < 1e-12
    assert upper_spectrum(high) == pytest.approx(0.5, rel=1e-10)  # |rfft| / W = A / 2
    assert upper_spectrum(3 * high) == pytest.approx(1.5, rel=1e-10)


@pytest.mark.parametrize("n", [8, 9, 100, 101])
def test_upper_spectrum_matches_the_formula(rng, n):
    x = rng.normal(size=n)
    amp = np.array([abs(sum(x[t] * np.exp(-2j * np.pi * k * t / n) for t in range(n))) / n
                    for k in range(n // 2 + 1)])
    assert upper_spectrum(x) == pytest.approx(amp[(n // 2 + 1) // 2 :].sum(), rel=1e-10)
