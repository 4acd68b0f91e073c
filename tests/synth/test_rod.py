"""The rod-tip accelerometer: contact dynamics, ADC and physical sanity of the presets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import stats

from feeler.errors import ParameterError
from feeler.synth import RodParameters, ballistic_contact, quantize, rod_signal
from feeler.synth.rod import drag_speed, lognormal_process

G = 9.81


def hf_fraction(x: np.ndarray, rate_hz: float, above_hz: float) -> float:
    p = np.abs(np.fft.rfft(x - x.mean())) ** 2
    f = np.fft.rfftfreq(x.size, 1 / rate_hz)
    return float(p[f > above_hz].sum() / p.sum())


@pytest.fixture(scope="module")
def signals() -> dict[str, np.ndarray]:
    return {s: rod_signal(s, 5.0, rng=11) for s in ("grass", "paving", "untiled_linoleum")}


# --- contact and flight -------------------------------------------------------------------


def test_flight_over_a_step_lasts_the_ballistic_fall_time():
    dt, depth = 1e-4, 2e-3
    h = np.r_[np.zeros(100), -depth * np.ones(400)]
    y = ballistic_contact(h, dt_s=dt, preload_mps2=G)
    flight = np.flatnonzero(y > h + 1e-12)
    assert flight[0] == 100
    assert len(flight) * dt == pytest.approx(np.sqrt(2 * depth / G), abs=2 * dt)
    # in flight the tip accelerates at exactly -preload
    acc = np.diff(y[flight[0] - 1 : flight[-1] + 1], 2) / dt**2
    np.testing.assert_allclose(acc, -G, rtol=1e-6)


def test_a_stronger_preload_shortens_the_flight():
    h = np.r_[np.zeros(50), -1e-3 * np.ones(300)]
    soft = ballistic_contact(h, dt_s=1e-4, preload_mps2=G)
    hard = ballistic_contact(h, dt_s=1e-4, preload_mps2=4 * G)
    assert (hard > h).sum() == pytest.approx((soft > h).sum() / 2, abs=2)


def test_the_tip_follows_ground_it_can_follow():
    t = np.arange(4000) * 1e-4
    h = 1e-4 * np.sin(2 * np.pi * 5 * t)  # peak acceleration 0.1 m/s², far below 1 g
    np.testing.assert_array_equal(ballistic_contact(h, dt_s=1e-4, preload_mps2=G), h)


def test_restitution_makes_the_tip_bounce_after_a_landing():
    dt = 1e-4
    x = np.arange(3000) * dt
    h = np.where(x < 0.01, 0.0, -1e-3) + np.where(x > 0.02, 1.5e-3, 0.0)  # drop, then a step up
    dead = ballistic_contact(h, dt_s=dt, preload_mps2=G, restitution=0.0, max_climb_mps=0.2)
    lively = ballistic_contact(h, dt_s=dt, preload_mps2=G, restitution=0.5, max_climb_mps=0.2)
    n_flights = [int(np.sum(np.diff((y > h + 1e-12).astype(int)) == 1)) for y in (dead, lively)]
    assert n_flights[1] > n_flights[0]


def test_max_climb_limits_the_launch_over_a_step_up():
    dt = 1e-4
    h = np.r_[np.zeros(100), 2e-3 * np.ones(2000)]
    free = ballistic_contact(h, dt_s=dt, preload_mps2=3 * G)
    capped = ballistic_contact(h, dt_s=dt, preload_mps2=3 * G, max_climb_mps=0.1)
    assert (capped - h).max() == pytest.approx(0.1**2 / (2 * 3 * G), rel=0.05)
    assert (free - h).max() > 100 * (capped - h).max()


@settings(max_examples=30, deadline=None)
@given(arrays(np.float64, st.integers(3, 300), elements=st.floats(-1e-2, 1e-2)))
def test_the_tip_never_goes_below_the_ground(h):
    y = ballistic_contact(h, dt_s=1e-4, preload_mps2=30.0, restitution=0.3, max_climb_mps=0.2)
    assert np.all(y >= h)


# --- ADC ------------------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, st.integers(1, 200), elements=st.floats(-5, 5)),
       st.integers(2, 16))
def test_quantize_gives_levels_in_range(x, bits):
    q = quantize(x, bits)
    scale = 2 ** (bits - 1)
    assert np.all(q >= -1) and np.all(q < 1)
    np.testing.assert_array_equal(q * scale, np.round(q * scale))
    inside = np.abs(x) < 1 - 1 / scale
    assert np.all(np.abs(q[inside] - x[inside]) <= 0.5 / scale + 1e-12)


def test_quantize_rejects_bad_bits():
    with pytest.raises(ParameterError, match="bits must be an integer >= 2 and <= 24"):
        quantize(np.zeros(3), 1)


# --- the signal ------------------------------------------------------------------------------


def test_same_seed_same_samples_other_seed_other_samples():
    a = rod_signal("paving", 1.0, rng=np.random.default_rng(5))
    b = rod_signal("paving", 1.0, rng=np.random.default_rng(5))
    c = rod_signal("paving", 1.0, rng=np.random.default_rng(6))
    d = rod_signal("paving", 1.0, rng=5)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, d)
    assert np.mean(a != c) > 0.5


def test_signal_is_8_bit_full_scale_fractions(signals):
    for x in signals.values():
        assert x.shape == (20_000,)
        assert x.min() >= -1.0 and x.max() < 1.0
        assert len(np.unique(x)) <= 256
        np.testing.assert_array_equal(x * 128, np.round(x * 128))
        assert len(np.unique(x)) > 20  # not stuck in a few levels


def test_rate_and_duration_set_the_length_and_bits_the_levels():
    x = rod_signal("carpet", 0.75, rate_hz=2000.0, rng=1)
    assert x.shape == (1500,)
    coarse = rod_signal("paving", 0.5, rng=1, bits=4)
    assert len(np.unique(coarse)) <= 16
    fine = rod_signal("paving", 0.5, rng=1, bits=None)
    assert len(np.unique(fine)) > 1000


def test_grass_has_less_high_frequency_energy_than_paving(signals):
    grass = hf_fraction(signals["grass"], 4000.0, 500.0)
    paving = hf_fraction(signals["paving"], 4000.0, 500.0)
    assert grass < 0.2 * paving


def test_paving_cracks_give_impacts_grass_does_not(signals):
    assert stats.kurtosis(signals["paving"]) > stats.kurtosis(signals["grass"]) + 3
    assert stats.kurtosis(signals["paving"]) > 3


def test_crack_spacing_shows_at_speed_over_spacing():
    """Panels every 0.6 m: impacts every 0.6 / v seconds, in the autocorrelation of x²."""
    rate = 4000.0
    for speed in (0.7, 1.0):
        x = rod_signal("computer_room", 8.0, rng=2, speed_mps=speed, difficulty=0.0)
        e = np.convolve(x**2, np.ones(40) / 40, mode="same")
        e -= e.mean()
        spec = np.fft.rfft(e, n=2 * e.size)
        ac = np.fft.irfft(np.abs(spec) ** 2)[: e.size]
        lags = np.arange(ac.size) / rate
        period = 0.6 / speed
        window = (lags > 0.5 * period) & (lags < 1.5 * period)
        peak = lags[window][np.argmax(ac[window])]
        assert peak == pytest.approx(period, abs=0.02)
        assert ac[window].max() > 0.3 * ac[0]


def test_a_faster_drag_gives_a_louder_signal():
    slow = rod_signal("untiled_linoleum", 2.0, rng=3, speed_mps=0.4, difficulty=0.0)
    fast = rod_signal("untiled_linoleum", 2.0, rng=3, speed_mps=1.0, difficulty=0.0)
    assert fast.std() > 1.3 * slow.std()


def test_rod_signal_checks_its_arguments():
    with pytest.raises(ParameterError, match="duration_s must be a finite number > 0, got 0"):
        rod_signal("grass", 0, rng=0)
    with pytest.raises(ParameterError, match="rate_hz must be a finite number > 0, got -4000"):
        rod_signal("grass", 1, rng=0, rate_hz=-4000)
    with pytest.raises(ParameterError, match=r"difficulty must be a finite number >= 0, got -0\.5"):
        rod_signal("grass", 1, rng=0, difficulty=-0.5)
    with pytest.raises(ParameterError, match="bits must be an integer"):
        rod_signal("grass", 1, rng=0, bits=0)
    with pytest.raises(ParameterError, match=r"rng must be a numpy\.random\.Generator"):
        rod_signal("grass", 1, rng="seed")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="unknown rod surface 'moon'"):
        rod_signal("moon", 1, rng=0)


def test_rod_parameters_are_validated():
    with pytest.raises(ParameterError, match="preload_mps2 must be a finite number > 0, got 0"):
        RodParameters(preload_mps2=0)
    with pytest.raises(ParameterError, match=r"damping_ratio must be a finite number > 0 and < 1, got 1\.5"):
        RodParameters(damping_ratio=1.5)
    with pytest.raises(ParameterError, match="oversample must be an integer >= 1"):
        RodParameters(oversample=0)


def test_drag_speed_has_the_requested_mean_and_spread():
    v = drag_speed(400_000, rate_hz=1000.0, speed_mps=0.7, variation=0.1, corr_s=0.5,
                   rng=np.random.default_rng(0))
    assert v.min() > 0
    assert v.mean() == pytest.approx(0.7, rel=0.02)
    assert np.std(np.log(v)) == pytest.approx(0.1, rel=0.1)
    m = lognormal_process(1000, rate_hz=1000.0, sigma=0.0, corr_s=0.5,
                          rng=np.random.default_rng(0))
    np.testing.assert_array_equal(m, 1.0)

