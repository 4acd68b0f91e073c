"""The feeler model: structure, learning, persistence."""

import numpy as np
import pytest
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from feeler.errors import DataError, FitWarning, ParameterError
from feeler.features import MultibandFeatures
from feeler.features.dilated import DilatedKernelFeatures
from feeler.features.stack import FeatureStack
from feeler.models import TrainedModel, load_model, make_model, save_model
from feeler.models.family import DILATED, SAFER, feeler_model
from feeler.models.selection import TopFeatures
from feeler.models.vote import GuardedVote
from feeler.synth.stress import resonance_classes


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
    assert isinstance(make_model("feeler")[0], MultibandFeatures)  # no dilated block
    m = feeler_model(channels=("ax", "ay", "az"), random_state=2, dilated="auto")
    stack, clf = m.named_steps["features"], m.named_steps["clf"]
    assert isinstance(stack, FeatureStack) and stack.min_samples == 256
    fx, kernels = stack.base, stack.extra
    assert isinstance(fx, MultibandFeatures) and fx.channels == ["ax", "ay", "az"]
    assert isinstance(kernels, DilatedKernelFeatures) and kernels.random_state == 2
    assert kernels.get_params()["n_kernels"] == DILATED["n_kernels"] and not kernels.diff
    assert isinstance(clf, GuardedVote) and clf.safer == SAFER
    assert fx.multiscale == "auto"
    assert isinstance(feeler_model(dilated=False)[0], MultibandFeatures)
    assert feeler_model(dilated=True)[0].min_samples == 0
    trees, linear = (est for _, est in clf.estimators)
    boost = trees.named_steps["boost"]
    assert isinstance(boost, HistGradientBoostingClassifier) and boost.random_state == 2
    assert boost.max_features == 0.3 and boost.l2_regularization == 0.1
    assert isinstance(trees.named_steps["select"], TopFeatures) and trees[0].k == 80
    assert isinstance(linear[-1], LogisticRegression) and linear[-1].C == 0.3
    assert linear.named_steps["select"].k == 224
    with pytest.raises(ParameterError, match="tree_features"):
        feeler_model(tree_features=0)
    with pytest.raises(ParameterError, match="max_features"):
        feeler_model(max_features=0.0)
    with pytest.raises(ParameterError, match="C"):
        feeler_model(C=-1.0)
    with pytest.raises(ParameterError, match="l2_regularization"):
        feeler_model(l2_regularization=-0.1)
    with pytest.raises(ParameterError, match="multiscale"):
        feeler_model(multiscale="yes")
    with pytest.raises(ParameterError, match="dilated"):
        feeler_model(dilated="yes")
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


def many_textures(seed, n_classes=20, n_windows=600, n_samples=400):
    """20 resonances, class sizes from a Dirichlet(0.3): a few large classes and several of
    one or two windows, as a set of many short recordings of uneven length gives."""
    return resonance_classes(n_classes=n_classes, n_windows=n_windows, n_samples=n_samples,
                             rng=seed)


def _old_trees(random_state):
    """The trees as the feeler model had them: shrinkage 0.3, 30 % of features per split,
    no L2 penalty on the leaf values."""
    return HistGradientBoostingClassifier(
        max_iter=30, learning_rate=0.3, max_leaf_nodes=15, max_bins=63, max_features=0.3,
        early_stopping=False, random_state=random_state)


def test_old_trees_collapse_on_many_uneven_classes_and_the_model_does_not():
    # 20 classes of 1 to 254 windows. The trees without an L2 penalty diverge (raw scores in
    # the thousands): by random_state alone they fit their own training windows at 100 % or
    # at 10 to 51 % (5 of these 8 seeds here; which ones moves with the floating-point
    # details of the machine, so the check asks for at least one). The feeler model trains
    # to 100 % on every seed.
    X, y = many_textures(2)
    F = MultibandFeatures().fit(X).transform(X)
    old = [_old_trees(rs).fit(F, y).score(F, y) for rs in range(8)]
    assert min(old) < 0.6 and max(old) == 1.0
    for rs in range(8):
        m = feeler_model(random_state=rs).fit(X, y)
        assert m.score(X, y) >= 0.99
        assert m[-1].members_refit_ == [] and m[-1].members_dropped_ == []


def _starved_linear():
    """A logistic regression so penalised (C = 1e-8) that it predicts the class frequencies:
    a trivial fit, every time (divergence of the trees is chaotic, this is not)."""
    return make_pipeline(StandardScaler(), LogisticRegression(C=1e-8))


def test_a_trivial_member_is_refitted_with_safer_settings_and_said_so():
    X, y = many_textures(1, n_classes=5, n_windows=100)
    F = MultibandFeatures().fit(X).transform(X)
    vote = GuardedVote([("trees", _old_trees(0)), ("linear", _starved_linear())],
                       safer={"linear": {"logisticregression__C": 1.0}})
    with pytest.warns(FitWarning, match=f"'linear' fitted its {len(y)} training windows no "):
        vote.fit(F, y)
    assert vote.members_refit_ == ["linear"] and vote.members_dropped_ == []
    linear = vote.named_estimators_["linear"]
    assert linear[-1].C == 1.0 and linear.score(F, np.searchsorted(vote.classes_, y)) >= 0.9
    # the feeler model's own refit settings are valid parameters of its members
    m = feeler_model()
    for name, est in m[-1].estimators:
        est.set_params(**SAFER[name])


def test_a_member_that_stays_trivial_is_dropped_and_all_trivial_is_an_error():
    from sklearn.dummy import DummyClassifier

    X = np.random.default_rng(0).normal(size=(60, 3))
    y = np.repeat(["a", "b", "c"], 20)
    X[20:40] += 3.0
    X[40:] -= 3.0
    vote = GuardedVote([("const", DummyClassifier()), ("lr", LogisticRegression())])
    with pytest.warns(FitWarning, match="'const' still fits"):
        vote.fit(X, y)
    assert vote.members_dropped_ == ["const"] and list(vote.named_estimators_) == ["lr"]
    np.testing.assert_allclose(vote.predict_proba(X), vote.estimators_[0].predict_proba(X))
    with pytest.warns(FitWarning), pytest.raises(DataError, match="no member of the vote"):
        GuardedVote([("const", DummyClassifier())]).fit(X, y)
    with pytest.raises(DataError, match="at least 2 classes"):
        GuardedVote([("lr", LogisticRegression())]).fit(X, np.repeat("a", 60))
    with pytest.raises(ParameterError, match="not in the vote"):
        GuardedVote([("lr", LogisticRegression())], safer={"trees": {}}).fit(X, y)


def test_the_dilated_block_joins_long_windows_only():
    X, y = many_textures(1, n_classes=3, n_windows=40)
    long_ = feeler_model(random_state=0, dilated="auto").fit(X, y)[0]
    short = feeler_model(random_state=0, dilated="auto").fit(X[..., :200], y)[0]
    assert short.extra_ is None and short.transform(X[:2, :, :200]).shape[1] == short.n_base_
    n_dil = len(long_.extra_.dilations_)
    assert long_.n_extra_ == X.shape[1] * n_dil * DILATED["n_kernels"] * 3
    assert long_.transform(X[:2]).shape == (2, long_.n_base_ + long_.n_extra_)


def test_same_random_state_same_model():
    X, y = many_textures(1, n_classes=5, n_windows=100)
    a = feeler_model(random_state=4).fit(X, y).predict_proba(X)
    b = feeler_model(random_state=4).fit(X, y).predict_proba(X)
    np.testing.assert_array_equal(a, b)


def test_bad_windows_are_refused_with_a_clear_error():
    X, y = many_textures(1, n_classes=3, n_windows=30)
    with pytest.raises(ParameterError, match="at least 256 samples"):
        feeler_model(multiscale=True).fit(X[..., :200], y)
    bad = X.copy()
    bad[3, 0, 10] = np.nan
    with pytest.raises(DataError, match="finite"):
        feeler_model().fit(bad, y)
    with pytest.raises(DataError, match="at least 2 classes"):
        feeler_model().fit(X, np.repeat("t00", len(X)))


def test_evaluate_counts_the_vote_members_the_guard_refitted():
    from sklearn.pipeline import Pipeline

    from feeler.evaluation import evaluate
    from feeler.signals import WindowSet

    X, y = many_textures(1, n_classes=5, n_windows=100)
    w = WindowSet(X, y, groups=np.arange(len(y)).astype(str), start_s=np.zeros(len(y)),
                  rate_hz=4000.0, channels=("ch0",))
    model = Pipeline([
        ("features", MultibandFeatures()),
        ("clf", GuardedVote([("trees", _old_trees(0)), ("linear", _starved_linear())],
                            safer={"linear": {"logisticregression__C": 1.0}})),
    ])
    with pytest.warns(FitWarning):
        d = evaluate(w, model, protocol="paper", n_splits=3, seed=1).to_dict()
    assert [s["members_refit"] for s in d["split_accuracies"]] == [1, 1, 1]
    assert d["members_refit"] == 3 and d["members_dropped"] == 0
