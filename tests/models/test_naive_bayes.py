"""StationaryNaiveBayes: hand-computable histograms, sums over samples, vectorisation, errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from feeler.errors import DataError, ParameterError
from feeler.models import MODELS, StationaryNaiveBayes, histogram_log_table, make_model


def _two_bin_case():
    # value_range (0, 2) with 2 bins: values < 1 → bin 0, >= 1 → bin 1.
    # class "a": 3 samples in bin 0, 1 in bin 1; class "b": 0 in bin 0, 4 in bin 1.
    X = np.array([[[0.5, 0.2, 0.7, 1.5]], [[1.2, 1.9, 1.1, 1.6]]])
    y = np.array(["a", "b"])
    return X, y


def test_hand_computed_log_probabilities():
    X, y = _two_bin_case()
    nb = StationaryNaiveBayes(n_bins=2, value_range=(0.0, 2.0), alpha=1.0).fit(X, y)
    # (count + 1) / (4 + 2): a → 4/6, 2/6; b → 1/6, 5/6.
    expected = np.log([[4 / 6, 1 / 6], [2 / 6, 5 / 6]])
    np.testing.assert_allclose(nb.log_table_[0], expected)
    # A window of 2 samples in bin 0 and 1 in bin 1 (and out-of-range samples at the edges).
    w = np.array([[[0.1, -5.0, 9.0]]])
    ll = nb.predict_log_likelihood(w)
    np.testing.assert_allclose(ll, [[2 * np.log(4 / 6) + np.log(2 / 6),
                                     2 * np.log(1 / 6) + np.log(5 / 6)]])
    np.testing.assert_allclose(nb.predict_proba(w).sum(axis=1), 1.0)
    p_a = (4 / 6) ** 2 * (2 / 6) / ((4 / 6) ** 2 * (2 / 6) + (1 / 6) ** 2 * (5 / 6))
    np.testing.assert_allclose(nb.predict_proba(w)[0, 0], p_a)
    assert nb.predict(w).tolist() == ["a"]


def test_alpha_changes_smoothing_exactly():
    X, y = _two_bin_case()
    nb = StationaryNaiveBayes(n_bins=2, value_range=(0.0, 2.0), alpha=0.5).fit(X, y)
    np.testing.assert_allclose(np.exp(nb.log_table_[0, :, 1]), [0.5 / 5, 4.5 / 5])


def test_priors_shift_the_posterior_not_the_likelihood():
    X, y = _two_bin_case()
    w = np.array([[[0.1, 1.5]]])
    flat = StationaryNaiveBayes(n_bins=2, value_range=(0.0, 2.0)).fit(X, y)
    skew = StationaryNaiveBayes(n_bins=2, value_range=(0.0, 2.0), priors=[0.1, 0.9]).fit(X, y)
    np.testing.assert_allclose(flat.predict_log_likelihood(w), skew.predict_log_likelihood(w))
    ratio = skew.predict_proba(w)[0, 1] / skew.predict_proba(w)[0, 0]
    np.testing.assert_allclose(ratio, 9 * flat.predict_proba(w)[0, 1] / flat.predict_proba(w)[0, 0])


def test_histogram_log_table_normalised():
    t = histogram_log_table(np.array([[0.0, 5.0], [3.0, 0.0], [1.0, 1.0]]), 1.0)
    np.testing.assert_allclose(np.exp(t).sum(axis=0), 1.0)


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(3)
    X = np.concatenate([rng.normal(0, 1, (30, 2, 100)), rng.laplace(0, 1, (30, 2, 100)),
                        rng.normal(0.5, 2, (30, 2, 100))])
    y = np.repeat(["n", "l", "w"], 30)
    return StationaryNaiveBayes(n_bins=16, use_differences=True).fit(X, y), rng


def test_window_likelihood_is_sum_of_sample_likelihoods(fitted):
    nb, rng = fitted
    nb = StationaryNaiveBayes(n_bins=16).fit(rng.normal(size=(20, 2, 50)), np.repeat([0, 1], 10))
    w = rng.normal(size=(1, 2, 40))
    per_sample = sum(nb.predict_log_likelihood(w[:, :, [i]]) for i in range(40))
    np.testing.assert_allclose(nb.predict_log_likelihood(w), per_sample)
    doubled = np.concatenate([w, w], axis=2)
    np.testing.assert_allclose(nb.predict_log_likelihood(doubled), 2 * nb.predict_log_likelihood(w))


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 6), st.integers(2, 60), st.integers(0, 2**32 - 1))
def test_batch_equals_per_window(n_windows, n_samples, seed):
    nb = StationaryNaiveBayes(n_bins=16, use_differences=True)
    rng = np.random.default_rng(0)
    nb.fit(rng.normal(size=(10, 2, 30)) * np.repeat([1, 3], 5)[:, None, None], np.repeat([0, 1], 5))
    X = np.random.default_rng(seed).normal(scale=2, size=(n_windows, 2, n_samples))
    batch = nb.predict_log_likelihood(X)
    single = np.concatenate([nb.predict_log_likelihood(X[i : i + 1]) for i in range(n_windows)])
    np.testing.assert_allclose(batch, single)


def test_separates_distributions_by_shape(fitted):
    nb, rng = fitted
    X = np.concatenate([rng.normal(0, 1, (10, 2, 100)), rng.laplace(0, 1, (10, 2, 100))])
    assert (nb.predict(X) == np.repeat(["n", "l"], 10)).mean() > 0.8


def test_bad_input():
    X = np.random.default_rng(0).normal(size=(4, 2, 20))
    y = [0, 0, 1, 1]
    nb = StationaryNaiveBayes().fit(X, y)
    with pytest.raises(DataError, match="fitted on 2 channel"):
        nb.predict_log_likelihood(X[:, :1])
    with pytest.raises(DataError, match="expected windows of shape"):
        nb.predict(X[None])
    with pytest.raises(DataError, match="at least 2 classes"):
        StationaryNaiveBayes().fit(X, [1, 1, 1, 1])
    with pytest.raises(DataError, match="4 windows but 3 labels"):
        StationaryNaiveBayes().fit(X, y[:3])
    with pytest.raises(DataError, match="at least one window"):
        StationaryNaiveBayes().fit(X[:, :, :0], y)
    with pytest.raises(ParameterError, match="n_bins must be an integer >= 1, got 0"):
        StationaryNaiveBayes(n_bins=0).fit(X, y)
    with pytest.raises(ParameterError, match="alpha must be a finite number > 0"):
        StationaryNaiveBayes(alpha=0).fit(X, y)
    with pytest.raises(ParameterError, match="value_range must be"):
        StationaryNaiveBayes(value_range=(1, 0)).fit(X, y)
    with pytest.raises(ParameterError, match="priors must be 2 positive numbers"):
        StationaryNaiveBayes(priors=[1.0]).fit(X, y)


def test_registered_factory():
    assert "naive-bayes" in MODELS
    pipe = make_model("naive-bayes", random_state=0)
    assert isinstance(pipe.steps[-1][1], StationaryNaiveBayes)
    with pytest.raises(ParameterError, match="pca must be None for naive-bayes"):
        make_model("naive-bayes", pca=3)


def test_skops_round_trip(tmp_path):
    import skops.io as sio

    rng = np.random.default_rng(1)
    X = rng.normal(size=(10, 2, 50)) * np.repeat([1.0, 2.0], 5)[:, None, None]
    nb = StationaryNaiveBayes(use_differences=True).fit(X, np.repeat(["a", "b"], 5))
    path = tmp_path / "nb.skops"
    sio.dump(nb, path)
    back = sio.load(path, trusted=sio.get_untrusted_types(file=path))
    np.testing.assert_array_equal(back.predict_log_likelihood(X), nb.predict_log_likelihood(X))
