"""The multiband features and the derived channels."""

import warnings

import numpy as np
import pytest

from feeler.errors import DataError
from feeler.features import (
    FEATURE_SETS,
    MULTIBAND_NAMES,
    FeatureExtractor,
    MultibandFeatures,
    derive_channels,
    log_band_powers,
    robust_time_stats,
    spectral_shape,
)
from feeler.features._multiband_fused import _pairwise_sum
from feeler.features.multiband import multiband


def test_log_band_power_peaks_in_the_band_of_a_sine():
    t = np.arange(1000) / 1000.0
    low, high = np.sin(2 * np.pi * 5 * t), np.sin(2 * np.pi * 300 * t)
    bl, bh = log_band_powers(low), log_band_powers(high)
    assert bl.shape == (12,)
    assert np.argmax(bh) > np.argmax(bl)
    # a gain of 10 shifts every log band power by log(100), it does not reshape them
    noise = np.random.default_rng(0).normal(size=1000)
    np.testing.assert_allclose(
        log_band_powers(10 * noise) - log_band_powers(noise), np.log(100), atol=1e-6
    )


def test_spectral_shape_and_time_stats_are_gain_invariant():
    x = np.random.default_rng(0).normal(size=(3, 2, 256))
    np.testing.assert_allclose(spectral_shape(5 * x), spectral_shape(x), atol=1e-9)
    a, b = robust_time_stats(x), robust_time_stats(5 * x)
    keep = [2, 3, 4, 5, 6, 7, 8, 10, 11]  # all but mean, log std, log diff std
    np.testing.assert_allclose(a[..., keep], b[..., keep], atol=1e-9)
    np.testing.assert_allclose(b[..., 1] - a[..., 1], np.log(5), atol=1e-9)


def test_registered_set_works_with_the_extractor():
    X = np.random.default_rng(1).normal(size=(4, 2, 300))
    F = FeatureExtractor("multiband").fit(X).transform(X)
    assert "multiband" in FEATURE_SETS.names()
    assert F.shape == (4, 2 * len(MULTIBAND_NAMES)) and np.isfinite(F).all()


def test_derived_channels_from_names():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(2, 10, 50))
    names = ("wx", "wy", "wz", "ax", "ay", "az", "curL", "curR", "velL", "velR")
    A, out = derive_channels(X, names)
    assert out[10:] == ("gyro_norm", "accel_norm", "wheel_speed", "wheel_turn",
                        "wheel_current", "wheel_load")
    np.testing.assert_allclose(A[:, 11], np.linalg.norm(X[:, 3:6], axis=1))
    np.testing.assert_allclose(A[:, 13], X[:, 8] - X[:, 9])
    same, names2 = derive_channels(X[:, :2], ("a", "b"))
    assert same.shape[1] == 2 and names2 == ("a", "b")


def test_transformer_names_and_constant_channels():
    X = np.zeros((3, 4, 170))
    X[:, 0] = np.random.default_rng(3).normal(size=(3, 170))
    fx = MultibandFeatures(channels=["curL", "curR", "velL", "velR"]).fit(X)
    F = fx.transform(X)
    assert np.isfinite(F).all()  # a robot standing still: constant channels stay finite
    assert F.shape == (3, 8 * len(MULTIBAND_NAMES)) == (3, len(fx.get_feature_names_out()))
    assert fx.get_feature_names_out()[-1] == "wheel_load__zero_crossings"
    with pytest.raises(DataError, match="fitted on 4 channel"):
        fx.transform(X[:, :3])
    with pytest.raises(DataError, match="channels names 2"):
        MultibandFeatures(channels=["a", "b"]).fit(X)


@pytest.mark.parametrize("n_samples", [1, 2, 3, 9, 170, 300, 4000])
def test_compiled_set_equals_the_numpy_functions_bit_for_bit(n_samples):
    rng = np.random.default_rng(n_samples)
    x = rng.normal(size=(5, 3, n_samples)) * 3 + 1
    x[0, 0] = 0.7  # a constant window: its features are rounding residue, orders and all
    x[1, 1, : n_samples // 2] = -0.0
    with np.errstate(all="ignore"), warnings.catch_warnings():  # one sample: no bins, nan
        warnings.simplefilter("ignore", RuntimeWarning)
        ref = np.concatenate([log_band_powers(x), spectral_shape(x), robust_time_stats(x)], -1)
        got = multiband(x)
    assert got.shape == (5, 3, len(MULTIBAND_NAMES))
    np.testing.assert_array_equal(got, ref)


def test_compiled_set_equals_the_numpy_functions_over_several_blocks():
    x = np.random.default_rng(7).normal(size=(70, 1, 4000))  # blocks of 32 windows
    x[33] = -0.0
    ref = np.concatenate([log_band_powers(x), spectral_shape(x), robust_time_stats(x)], -1)
    np.testing.assert_array_equal(multiband(x), ref)


@pytest.mark.parametrize("n", [0, 1, 7, 8, 127, 128, 129, 170, 1000, 16000])
def test_pairwise_sum_adds_as_numpy_does(n):
    rng = np.random.default_rng(n)
    a = rng.normal(size=n + 3) * 10.0 ** rng.uniform(-4, 4, size=n + 3)  # rounding shows
    frames, partial = np.empty((64, 3), dtype=np.int64), np.empty(64)
    assert _pairwise_sum(a, 3, n, frames, partial) == np.sum(a[3:])


def test_transformer_equals_the_set_of_the_derived_channels():
    X = np.random.default_rng(4).normal(size=(6, 10, 120))
    names = ("wx", "wy", "wz", "ax", "ay", "az", "curL", "curR", "velL", "velR")
    A, _ = derive_channels(X, names)
    F = MultibandFeatures(channels=names).fit(X).transform(X)
    np.testing.assert_array_equal(F, multiband(A).reshape(6, -1))
