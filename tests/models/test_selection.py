"""TopFeatures: the k features with the largest ANOVA F."""

import warnings

import numpy as np
import pytest
from sklearn.feature_selection import SelectKBest, f_classif

from feeler.errors import ParameterError
from feeler.models.selection import TopFeatures


def test_keeps_the_k_most_separating_features_as_select_k_best_does():
    rng = np.random.default_rng(0)
    y = np.repeat([0, 1, 2], 30)
    X = rng.normal(size=(90, 12))
    X[:, 3] += 2.0 * y  # strongly separating
    X[:, 7] += 0.8 * y  # weakly separating
    sel = TopFeatures(k=2).fit(X, y)
    assert sel.get_support(indices=True).tolist() == [3, 7]
    assert sel.transform(X).shape == (90, 2)
    ref = SelectKBest(f_classif, k=5).fit(X, y)
    np.testing.assert_array_equal(TopFeatures(k=5).fit(X, y).get_support(), ref.get_support())


def test_keeps_everything_when_k_is_not_below_the_feature_count_and_stays_quiet():
    rng = np.random.default_rng(1)
    X, y = rng.normal(size=(40, 3)), np.repeat([0, 1], 20)
    X[:, 1] = 5.0  # constant: F undefined, ranked last
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sel = TopFeatures(k=3).fit(X, y)
        assert sel.get_support().all()
        assert TopFeatures(k=2).fit(X, y).get_support().tolist() == [True, False, True]
    assert sel.scores_[1] == -np.inf


def test_refuses_a_bad_k():
    X, y = np.zeros((4, 2)), np.array([0, 0, 1, 1])
    with pytest.raises(ParameterError, match="k"):
        TopFeatures(k=0).fit(X, y)
