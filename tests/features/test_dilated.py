"""The dilated kernel features: MiniRocket's kernels and PPV pooling, held to NumPy."""

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.features.dilated import (
    KERNELS,
    DilatedKernelFeatures,
    dilated_convolution,
    dilations,
    ppv,
)


def _reference_convolution(x, d, kernels, stride=1):
    """Plain NumPy: weights 2 at the kernel's taps, -1 elsewhere, "same", zero padded."""
    w = -np.ones((len(kernels), 9))
    for i, taps in enumerate(kernels):
        w[i, taps] = 2.0
    padded = np.pad(x, 4 * d)
    idx = np.arange(0, len(x), stride)[:, None] + d * np.arange(9)
    return w @ padded[idx].T


def test_kernels_are_minirockets_84():
    assert KERNELS.shape == (84, 3) and len({tuple(k) for k in KERNELS}) == 84
    # weights 2 and -1 sum to 0: a constant signal gives 0 away from the padded ends
    out = dilated_convolution(np.full(100, 3.0), 2, KERNELS[:5])
    np.testing.assert_allclose(out[:, 8:-8], 0.0, atol=1e-12)


@pytest.mark.parametrize(("n", "d", "stride"), [(9, 1, 1), (200, 3, 1), (1000, 40, 3)])
def test_convolution_is_the_numpy_reference(n, d, stride):
    rng = np.random.default_rng(n)
    x = rng.normal(size=n)
    k = KERNELS[rng.choice(84, 7, replace=False)]
    np.testing.assert_allclose(dilated_convolution(x, d, k, stride),
                               _reference_convolution(x, d, k, stride), atol=1e-12)


def test_ppv_is_the_proportion_above_each_bias():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(3, 2, 300))
    dil = np.array([1, 4, 20])
    k = np.stack([KERNELS[rng.choice(84, 5, replace=False)] for _ in dil])
    B = rng.normal(size=(2, 3, 5, 2))
    F = ppv(X, dil, k, B, stride=2).reshape(3, 2, 3, 5, 2)
    for w in range(3):
        for c in range(2):
            for a, d in enumerate(dil):
                conv = _reference_convolution(X[w, c], d, k[a], 2)
                ref = np.mean(conv[:, :, None] > B[c, a][:, None, :], axis=1)
                np.testing.assert_allclose(F[w, c, a], ref)


def test_dilations_span_the_window():
    d = dilations(4000, 8)
    assert d[0] == 1 and 3999 // 8 - 1 <= d[-1] <= 3999 // 8 and len(d) == 8
    assert dilations(9, 8).tolist() == [1]
    assert np.all(np.diff(dilations(170, 8)) > 0)


def test_biases_are_training_quantiles_and_separate_textures():
    rng = np.random.default_rng(4)
    smooth = np.cumsum(rng.normal(size=(20, 1, 512)), axis=-1)  # low-frequency
    rough = rng.normal(size=(20, 1, 512))  # white
    X = np.concatenate([smooth, rough])
    fx = DilatedKernelFeatures(n_dilations=3, n_kernels=4, quantiles=(0.25, 0.75), diff=False,
                               fit_windows=40, random_state=0).fit(X)
    F = fx.transform(X)
    assert F.shape == (40, 24) and np.all((F >= 0) & (F <= 1))
    # over the fitted windows, 75 % (25 %) of each kernel's outputs lie above its bias at the
    # 0.25 (0.75) quantile
    np.testing.assert_allclose(F.mean(axis=0), np.tile([0.75, 0.25], 12), atol=0.02)
    # the two textures' PPVs differ somewhere by far more than window-to-window noise
    gap = np.abs(F[:20].mean(axis=0) - F[20:].mean(axis=0))
    assert gap.max() > 0.3
    # deterministic under random_state
    again = DilatedKernelFeatures(n_dilations=3, n_kernels=4, quantiles=(0.25, 0.75), diff=False,
                                  fit_windows=40, random_state=0).fit(X)
    np.testing.assert_array_equal(again.transform(X), F)


def test_diff_doubles_the_inputs_and_long_windows_are_strided():
    X = np.random.default_rng(5).normal(size=(4, 2, 3000))
    fx = DilatedKernelFeatures(n_dilations=2, n_kernels=3, max_positions=1000,
                               random_state=1).fit(X)
    assert fx.stride_ == 3 and fx.biases_.shape == (4, 2, 3, 3)
    assert fx.transform(X).shape == (4, 4 * 2 * 3 * 3)


def test_bad_input_is_refused():
    X = np.random.default_rng(6).normal(size=(4, 1, 100))
    with pytest.raises(ParameterError, match="at least 9 samples"):
        DilatedKernelFeatures().fit(X[..., :8])
    with pytest.raises(ParameterError, match="n_kernels"):
        DilatedKernelFeatures(n_kernels=85).fit(X)
    with pytest.raises(ParameterError, match="quantiles"):
        DilatedKernelFeatures(quantiles=(0.5, 1.0)).fit(X)
    with pytest.raises(ParameterError, match="max_positions"):
        DilatedKernelFeatures(max_positions=0).fit(X)
    bad = X.copy()
    bad[1, 0, 5] = np.nan
    with pytest.raises(DataError, match="finite"):
        DilatedKernelFeatures().fit(bad)
    fx = DilatedKernelFeatures(random_state=0).fit(X)
    with pytest.raises(DataError, match="fitted on windows of 1 channel"):
        fx.transform(X[..., :90])
    with pytest.raises(ParameterError, match="kernels must be"):
        dilated_convolution(X[0, 0], 1, np.array([[0, 1, 9]]))
