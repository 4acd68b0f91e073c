"""The compiled paper-8 sweep against the numpy reference definitions."""

import numpy as np
import pytest

from feeler.errors import DataError
from feeler.features import _fused, paper8


def _reference(x, low, step, n_levels):
    mu, m2, m3, m4, m5 = paper8.central_moments(x)
    skew, kurt, mom5 = paper8.standardise(mu, m2, m3, m4, m5)
    cross = np.stack(
        [
            paper8.uniform_crossings(x[:, c], low=low[c], step=step[c], n_levels=n_levels)
            for c in range(x.shape[1])
        ],
        axis=1,
    )
    return np.stack(
        [mu, m2, skew, kurt, mom5, cross, paper8.total_variation(x), paper8.upper_spectrum(x)],
        axis=-1,
    )


@pytest.mark.parametrize("n_samples", [1, 2, 3, 200, 257, 4000])
@pytest.mark.parametrize("n_channels", [1, 3])
def test_matches_the_numpy_reference(n_samples, n_channels):
    rng = np.random.default_rng(n_samples * 10 + n_channels)
    x = rng.standard_t(4, size=(7, n_channels, n_samples)) * np.arange(1, n_channels + 1)[:, None]
    x += 3.0  # an offset, as gravity gives an accelerometer
    x = np.round(x * 16) / 16 + 1 / 64  # quantised, but no sample exactly on a level
    low = np.full(n_channels, -1.0)
    step = np.linspace(0.25, 0.5, n_channels)
    got = _fused.paper8_features(x, low=low, step=step, n_levels=20)
    want = _reference(x, low, step, 20)
    assert got.shape == (7, n_channels, 8)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(got[..., 5], want[..., 5])  # crossing counts are exact


def test_constant_and_two_valued_windows():
    x = np.stack([np.full(100, 0.1), np.tile([0.0, 1.0], 50)])[:, None]
    F = _fused.paper8_features(x, low=np.array([0.25]), step=np.array([0.25]), n_levels=3)
    np.testing.assert_allclose(F[0, 0], [0.1, 0, 0, 0, 0, 0, 0, 0], atol=1e-15)
    # 0/1 alternation: mean 1/2, variance 1/4, kurtosis -2, 99 steps of 1 crossing 3 levels each
    np.testing.assert_allclose(F[1, 0, :7], [0.5, 0.25, 0, -2, 0, 99 * 3, 99], atol=1e-12)


def test_levels_clip_at_both_ends():
    """Samples far outside the levels count as below all or above all of them."""
    x = np.array([[[-1e6, 1e6, -1e6]]])
    F = _fused.paper8_features(x, low=np.array([0.0]), step=np.array([1.0]), n_levels=5)
    assert F[0, 0, 5] == 10.0


def test_empty_batch_and_empty_windows():
    empty = _fused.paper8_features(np.empty((0, 2, 50)), low=np.zeros(2), step=np.ones(2),
                                   n_levels=4)
    assert empty.shape == (0, 2, 8)
    with pytest.raises(DataError, match="at least one sample"):
        _fused.paper8_features(np.empty((3, 1, 0)), low=np.zeros(1), step=np.ones(1), n_levels=4)


def test_works_where_numba_cannot_cache(tmp_path):
    """No usable cache location (here: an unknown locator): compile per process, same numbers."""
    import os
    import subprocess
    import sys

    code = (
        "import numpy as np\n"
        "from feeler.features import _fused\n"
        "x = np.sin(np.arange(400.0))[None, None]\n"
        "F = _fused.paper8_features(x, low=np.array([-0.9]), step=np.array([0.1]), n_levels=19)\n"
        "print(repr(float(F[0, 0, 6])))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_LOCATOR_CLASSES": "NoSuchLocator"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stderr
    x = np.sin(np.arange(400.0))[None, None]
    assert float(out.stdout) == pytest.approx(float(paper8.total_variation(x)[0, 0]), rel=1e-12)
