"""Signed-log compression of heavy-tailed window features."""

import numpy as np
import pytest

from feeler.models.scaling import SignedLogScaler, signed_log


def test_signed_log_is_odd_linear_near_zero_and_logarithmic_in_the_tails():
    s = np.array([2.0])
    x = np.array([[-1e-6], [1e-6], [2.0], [2e6]])
    y = signed_log(x, s).ravel()
    assert y[0] == pytest.approx(-y[1]) and y[1] == pytest.approx(0.5e-6, rel=1e-5)
    assert y[2] == pytest.approx(np.log(2.0))
    assert y[3] == pytest.approx(np.log1p(1e6))


def test_scaler_uses_the_median_magnitude_and_tames_one_outlier():
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.lognormal(0, 1, 200), np.zeros(200)])
    X[0, 0] = 1e6  # one window over an impact
    sc = SignedLogScaler().fit(X)
    assert sc.scale_[0] == pytest.approx(np.median(np.abs(X[:, 0])))
    assert sc.scale_[1] == 1.0  # an all-zero feature keeps unit scale
    Y = sc.transform(X)
    np.testing.assert_array_equal(Y[:, 1], 0.0)
    # standardised raw, the outlier sets the scale and the other windows sit at one point;
    # compressed, they keep a spread of the order of the feature's standard deviation
    def bulk_spread(v):
        return ((v - v.mean()) / v.std())[1:].std()

    assert bulk_spread(X[:, 0]) < 0.01
    assert bulk_spread(Y[:, 0]) > 0.3
    assert list(sc.get_feature_names_out()) == ["x0", "x1"]
