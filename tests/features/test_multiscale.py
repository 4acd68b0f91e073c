"""The multiscale features: Welch's spectrum, its cepstrum, its fluctuation over frames."""

import numpy as np
import pytest
from scipy.fft import dct
from scipy.signal import welch

from feeler.errors import DataError, ParameterError
from feeler.features import MULTISCALE_NAMES, MultibandFeatures, multiscale, welch_power
from feeler.features._multiscale_fused import multiscale_plan
from feeler.features.multiband import log_band_powers, robust_time_stats, spectral_shape
from feeler.features.multiscale import _plan, frame_length, multiscale_reference


def test_frame_averaged_spectrum_is_scipys_welch():
    x = np.random.default_rng(0).normal(size=(3, 4000))
    L = frame_length(4000)
    S = welch_power(x)
    assert L == 512 and S.shape == (3, 14, 257)  # 14 half-overlapping frames
    _, ref = welch(x, window=np.hanning(L), nperseg=L, noverlap=L // 2, detrend="constant",
                   scaling="density", fs=1.0, axis=-1)
    # scipy's one-sided density doubles every bin but DC and Nyquist
    np.testing.assert_allclose(2 * S.mean(axis=-2)[:, 1:-1], ref[:, 1:-1], rtol=1e-10)


def test_bands_cepstrum_and_gain():
    rng = np.random.default_rng(1)
    t = np.arange(4000) / 4000.0
    low, high = (np.sin(2 * np.pi * f * t) + 0.01 * rng.normal(size=4000) for f in (60, 1500))
    fl, fh = multiscale(low), multiscale(high)
    assert fl.shape == (len(MULTISCALE_NAMES),) == (44,)
    assert np.argmax(fl[:24]) < np.argmax(fh[:24])
    # the cepstrum is the DCT of the band log powers without its level term
    np.testing.assert_allclose(fl[24:36], dct(fl[:24], norm="ortho")[1:13])
    # a gain shifts every log band power by its log and leaves the shape terms alone
    noise = rng.normal(size=(2, 2000))
    a, b = multiscale(noise), multiscale(10 * noise)
    np.testing.assert_allclose(b[:, :24] - a[:, :24], np.log(100), atol=1e-6)
    np.testing.assert_allclose(b[:, 24:], a[:, 24:], atol=1e-6)


def test_fluctuation_sees_bursts_a_steady_signal_lacks():
    rng = np.random.default_rng(2)
    steady = rng.normal(size=4000)
    bursts = steady * np.repeat(np.tile([0.1, 3.0], 4), 500)  # on-off texture
    s, b = multiscale(steady), multiscale(bursts)
    names = list(MULTISCALE_NAMES)
    for k in ("mod3", "energy_std", "energy_peak"):
        assert b[names.index(k)] > 3 * s[names.index(k)]


def test_too_short_windows_are_refused():
    with pytest.raises(ParameterError, match="at least 256 samples"):
        multiscale(np.zeros((2, 255)))
    X = np.random.default_rng(0).normal(size=(4, 1, 200))
    with pytest.raises(ParameterError, match="multiscale=True needs windows of at least 256"):
        MultibandFeatures(multiscale=True).fit(X)
    assert MultibandFeatures(multiscale="auto").fit(X).multiscale_ is False
    with pytest.raises(ParameterError, match="multiscale must be"):
        MultibandFeatures(multiscale="on").fit(X)


def test_transformer_adds_the_block_after_each_channels_multiband_features():
    X = np.random.default_rng(3).normal(size=(5, 3, 1000))
    fx = MultibandFeatures(channels=["ax", "ay", "az"], multiscale="auto").fit(X)
    F = fx.transform(X)
    assert fx.multiscale_ and F.shape == (5, 4 * 72)  # 3 channels and accel_norm
    names = list(fx.get_feature_names_out())
    assert names[28] == "ax__ms_wband0" and names[72] == "ay__logband0"
    np.testing.assert_allclose(F[:, 28:72], multiscale(X[:, 0]))
    plain = MultibandFeatures(channels=["ax", "ay", "az"]).fit(X).transform(X)
    np.testing.assert_array_equal(F[:, :28], plain[:, :28])
    with pytest.raises(DataError, match="fitted on windows of 1000 samples, got 800"):
        fx.transform(X[..., :800])


@pytest.mark.parametrize(
    ("n_samples", "shape"),
    [(256, (7, 2)), (256, ()), (257, (3,)), (511, (2, 3)), (512, (1, 1)), (1000, (4, 2)),
     (4000, ()), (4000, (1, 1)), (4000, (40, 1)), (9000, (3, 2)), (20000, (2,))],
)
def test_compiled_block_equals_the_numpy_reference_bit_for_bit(n_samples, shape):
    # lengths of a 100 Hz .. 10 kHz signal's windows; one row and many (the reference sums a
    # frame pairwise when it is alone and sample by sample among several), several blocks
    rng = np.random.default_rng(n_samples + len(shape))
    x = rng.normal(size=(*shape, n_samples)) * 10.0 ** rng.uniform(-3, 3) + rng.uniform(-5, 5)
    if x.ndim > 1:
        x[0] = 0.7  # a constant window: its features are rounding residue, orders and all
        x.reshape(-1, n_samples)[-1, : n_samples // 2] = -0.0
    got = multiscale(x)
    assert got.shape == (*shape, 44)
    np.testing.assert_array_equal(got, multiscale_reference(x))


def test_all_zero_and_impulse_windows_equal_the_reference():
    x = np.zeros((3, 1, 256))
    x[1, 0, 100] = 1.0  # one impulse: all but one frame silent
    x[2] = -0.0
    np.testing.assert_array_equal(multiscale(x), multiscale_reference(x))


def test_transformer_equals_the_numpy_references():
    X = np.random.default_rng(5).normal(size=(6, 2, 700)) * 3 + 1
    X[2, 1] = -1.5
    F = MultibandFeatures(multiscale="auto").fit(X).transform(X).reshape(6, 2, 72)
    mb = np.concatenate([log_band_powers(X), spectral_shape(X), robust_time_stats(X)], -1)
    np.testing.assert_array_equal(F[..., :28], mb)
    np.testing.assert_array_equal(F[..., 28:], multiscale_reference(X))


def test_plan_is_computed_once_per_length_and_read_only():
    p = _plan(4000)
    assert _plan(4000) is p and (p.frame, p.n_frames, p.n_features) == (512, 14, 44)
    assert p.starts.tolist() == list(range(0, 13 * 256 + 1, 256))
    np.testing.assert_array_equal(p.window, np.hanning(512))
    for a in (p.starts, p.window, p.edges, p.coarse_edges):
        assert not a.flags.writeable
    q = multiscale_plan(256, 64, 24, 12, 6)  # the shortest frames: 33 bins, 24 bands
    assert q.n_frames == 7 and q.edges[-1] == 33 and np.all(np.diff(q.edges) >= 1)
    with pytest.raises(ParameterError, match="at least 256 samples"):
        _plan(255)
