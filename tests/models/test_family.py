"""The feeler model: structure, learning, persistence."""

import numpy as np
import pytest
from sklearn.ensemble import HistGradientBoostingClassifier, VotingClassifier
from sklearn.linear_model import LogisticRegression

from feeler.errors import ParameterError
from feeler.features import MultibandFeatures
from feeler.models import TrainedModel, load_model, make_model, save_model
from feeler.models.family import feeler_model
from feeler.models.selection import TopFeatures


def textures(rng, n_per_class=60, n_samples=400):
    """Two channels: white noise ('rough') or noise through a 20-sample moving average ('smooth')."""
    X, y = [], []
    for label in ("rough", "smooth"):
        for _ in range(n_per_class):
            x = rng.normal(0, 1, (2, n_samples + 19))
            if label == "smooth":
                x = np.apply_along_axis(lambda r: np.convolve(r, np.ones(20) / 20, "valid"), 1, x)
                x *= 4.5  # about the rough noise's level: the spectrum, not the gain, tells
            X.append(x[:, :n_samples])
            y.append(label)
    return np.array(X), np.array(y)


def test_structure_and_refusals():
    m = make_model("feeler", channels=("ax", "ay", "az"), random_state=2)
    fx, clf = m.named_steps["features"], m.named_steps["clf"]
    assert isinstance(fx, MultibandFeatures) and fx.channels == ["ax", "ay", "az"]
    assert isinstance(clf, VotingClassifier) and clf.voting == "soft"
    trees, linear = (est for _, est in clf.estimators)
    boost = trees.named_steps["boost"]
    assert isinstance(boost, HistGradientBoostingClassifier) and boost.random_state == 2
    assert boost.max_features == 0.3
    assert isinstance(trees.named_steps["select"], TopFeatures) and trees[0].k == 80
    assert isinstance(linear[-1], LogisticRegression) and linear[-1].C == 0.3
    assert linear.named_steps["select"].k == 224
    with pytest.raises(ParameterError, match="tree_features"):
        feeler_model(tree_features=0)
    with pytest.raises(ParameterError, match="max_features"):
        feeler_model(max_features=0.0)
    with pytest.raises(ParameterError, match="C"):
        feeler_model(C=-1.0)
    with pytest.raises(ParameterError, match="pca"):
        make_model("feeler", pca=2)
    with pytest.raises(ParameterError, match="multiband"):
        make_model("feeler", features="rich")


def test_learns_spectra_and_round_trips_through_skops(tmp_path):
    rng = np.random.default_rng(0)
    X, y = textures(rng)
    m = make_model("feeler", random_state=0).fit(X[::2], y[::2])
    assert np.mean(m.predict(X[1::2]) == y[1::2]) >= 0.9  # chance: 0.5
    F = m.named_steps["features"].transform(X)
    vote = m.named_steps["clf"]
    mean = np.mean([est.predict_proba(F) for est in vote.estimators_], axis=0)
    np.testing.assert_allclose(m.predict_proba(X), mean)  # the soft vote: mean probability
    tm = TrainedModel(m, 0.1, 4000.0, ("ch0", "ch1"), tuple(m.classes_))
    back = load_model(save_model(tmp_path / "m.skops", tm))
    np.testing.assert_allclose(back.estimator.predict_proba(X), m.predict_proba(X))


def test_trees_and_linear_model_see_the_most_separating_features():
    rng = np.random.default_rng(1)
    X, y = textures(rng, n_per_class=30, n_samples=200)
    m = feeler_model(random_state=0, tree_features=10, linear_features=20).fit(X, y)
    trees, linear = m.named_steps["clf"].estimators_
    assert trees[0].get_support().sum() == 10 and linear[0].get_support().sum() == 20
    assert trees.named_steps["boost"].n_features_in_ == 10
    # the logistic regression runs on float32, its coefficients stay float64-compatible
    assert linear.named_steps["float32"].transform(np.ones((1, 20))).dtype == np.float32
    proba = m.predict_proba(X)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, rtol=1e-6)
    assert np.mean(m.predict(X) == y) >= 0.9
