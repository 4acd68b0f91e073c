"""feeler's own features: band powers, spectral shape, quantiles and roughness."""

import numpy as np
import pytest

from feeler.errors import ParameterError
from feeler.features import (
    band_log_power,
    diff_std,
    quantiles,
    rms,
    spectral_centroid,
    spectral_flatness,
)

N = 512


def _tone(fraction_of_nyquist: float, n: int = N, amplitude: float = 1.0) -> np.ndarray:
    t = np.arange(n)
    return amplitude * np.sin(np.pi * fraction_of_nyquist * t + 0.4)


@pytest.mark.parametrize("band", range(8))
def test_band_log_power_puts_a_tone_in_its_band(band):
    p = band_log_power(_tone((band + 0.5) / 8), n_bands=8)
    assert p.shape == (8,)
    assert int(np.argmax(p)) == band
    others = np.delete(p, band)
    assert p[band] - others.max() > 2.0  # more than 100 times the power of any other band


def test_band_log_power_scales_with_amplitude_squared():
    p1 = band_log_power(_tone(0.3), n_bands=4)
    p10 = band_log_power(_tone(0.3, amplitude=10.0), n_bands=4)
    assert p10[1] - p1[1] == pytest.approx(2.0, abs=1e-6)


def test_band_log_power_shapes_and_arguments(rng):
    x = rng.normal(size=(3, 2, 64))
    assert band_log_power(x, n_bands=5).shape == (3, 2, 5)
    short = band_log_power(rng.normal(size=4), n_bands=8)  # 3 bins for 8 bands
    assert short.shape == (8,) and np.isfinite(short).all()
    with pytest.raises(ParameterError, match="n_bands must be >= 1, got 0"):
        band_log_power(x, n_bands=0)


def test_spectral_flatness_noise_versus_tone(rng):
    noise = spectral_flatness(rng.normal(size=(20, N)))
    tone = spectral_flatness(_tone(0.3))
    assert noise.min() > 0.3  # a white periodogram: exp(-Euler gamma) ~ 0.56 on average
    assert tone < 0.01
    assert np.all(noise <= 1.0)


def test_spectral_centroid_of_a_tone_and_a_constant():
    for f in (0.1, 0.25, 0.7):
        assert spectral_centroid(_tone(f)) == pytest.approx(f, abs=0.01)
    assert spectral_centroid(np.full(64, 4.0)) == 0.0


def test_rms_and_diff_std(rng):
    assert rms(_tone(0.25, amplitude=2.0)) == pytest.approx(np.sqrt(2.0), rel=1e-6)
    x = rng.normal(size=(4, 33))
    np.testing.assert_allclose(rms(x), np.sqrt((x**2).mean(axis=-1)), rtol=1e-12)
    np.testing.assert_allclose(diff_std(x), np.std(np.diff(x, axis=-1), axis=-1), rtol=1e-12)
    ramp = np.arange(10.0) * 0.5  # a constant slope is smooth
    assert diff_std(ramp) == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_array_equal(diff_std(np.ones((3, 1))), [0.0, 0.0, 0.0])


def test_quantiles_of_the_mean_removed_window(rng):
    x = rng.normal(5.0, 1.0, size=(3, 101))
    q = (0.1, 0.5, 0.9)
    got = quantiles(x, q=q)
    assert got.shape == (3, 3)
    for i in range(3):
        np.testing.assert_allclose(got[i], np.quantile(x[i] - x[i].mean(), q), rtol=1e-12)
    sym = quantiles(np.array([-2.0, -1.0, 0.0, 1.0, 2.0]), q=(0.0, 0.5, 1.0))
    np.testing.assert_allclose(sym, [-2.0, 0.0, 2.0])
