"""Filters, the rod resonance and the ADC."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.synth.sensor import drifting_resonance, lowpass, resonator

FS = 8000.0


def sine_gain(f_hz: float, **kw) -> float:
    t = np.arange(int(2 * FS)) / FS
    x = np.sin(2 * np.pi * f_hz * t)
    y = resonator(x, 450.0, 0.05, FS, **kw)
    return float(np.sqrt(2) * y[int(FS) :].std())


def test_resonator_gain_is_one_at_dc_and_peaks_at_the_resonance():
    zeta = 0.05
    assert resonator(np.ones(4000), 450.0, zeta, FS)[-1] == pytest.approx(1.0, rel=1e-6)
    peak = np.sqrt(1 + (2 * zeta) ** 2) / (2 * zeta)  # |H(jω₀)|
    assert sine_gain(450.0) == pytest.approx(peak, rel=0.02)
    assert sine_gain(1800.0) < 0.2 * sine_gain(450.0)


def test_drifting_resonance_without_drift_is_the_resonator():
    x = np.random.default_rng(0).standard_normal(4000)
    f0 = np.full(x.size, 450.0)
    np.testing.assert_allclose(drifting_resonance(x, f0, 0.05, FS, 0.0),
                               resonator(x, 450.0, 0.05, FS))
    np.testing.assert_allclose(drifting_resonance(x, f0, 0.05, FS, 0.08),
                               resonator(x, 450.0, 0.05, FS), atol=1e-12)


def test_drifting_resonance_follows_the_frequency():
    """The output spectrum peaks where f0 sits, half the time at 400 Hz, half at 500 Hz."""
    n = int(4 * FS)
    x = np.random.default_rng(1).standard_normal(n)
    f0 = np.where(np.arange(n) < n // 2, 400.0, 500.0)
    y = drifting_resonance(x, f0, 0.03, FS, 0.1)
    f = np.fft.rfftfreq(n // 2, 1 / FS)
    for half, expected in ((y[: n // 2], 400.0), (y[n // 2 :], 500.0)):
        p = np.abs(np.fft.rfft(half)) ** 2
        smooth = np.convolve(p, np.ones(51) / 51, mode="same")
        assert f[np.argmax(smooth)] == pytest.approx(expected, abs=15)
    assert drifting_resonance(np.ones(2000), f0[:2000], 0.03, FS, 0.1)[-1] == pytest.approx(1.0)


def test_lowpass_passes_dc_cuts_high_frequencies_and_skips_above_nyquist():
    t = np.arange(8000) / FS
    x = 1.0 + np.sin(2 * np.pi * 2000 * t)
    y = lowpass(x, 100.0, FS)
    assert y[0] == pytest.approx(1.0, abs=0.05)  # started at steady state, no step
    assert y[4000:].std() < 0.01
    assert lowpass(x, 0.45 * FS, FS) is x
