"""WindowlessClustering: J by hand, its gradient, degeneracy, runs, determinism, accuracy."""

import numpy as np
import pytest
from scipy.optimize import approx_fprime
from sklearn.cluster import KMeans
from sklearn.mixture import GaussianMixture

from feeler.errors import DataError, ParameterError
from feeler.evaluation import best_permutation_accuracy
from feeler.models import (
    WindowlessClustering,
    windowless_objective,
)
from feeler.models.windowless import _Layout, _log_resp, _pair_mask, _penalised, _posteriors
from feeler.synth import switching_sequence

# Four samples, two classes. Column 0: 0.9, 0.7, 0.2, 0.4 (column 1 = 1 − column 0).
# Differences −0.2, −0.5, 0.2 → Σ d² = 0.04 + 0.25 + 0.04 = 0.33 per column.
# Mean 0.55, deviations ±0.35, ±0.15 → var = (2·0.1225 + 2·0.0225) / 4 = 0.0725.
P4 = np.array([[0.9, 0.1], [0.7, 0.3], [0.2, 0.8], [0.4, 0.6]])
VAR4 = 0.0725


def test_objective_hand_computed():
    assert windowless_objective(P4) == pytest.approx(2 * 0.33 / VAR4**2, rel=1e-9)
    # Hard, persistent posteriors: Σ d² = 1 per column, var = 1/4 → 2 · 1 / (1/16) = 32.
    assert windowless_objective([[1, 0], [1, 0], [0, 1], [0, 1]]) == pytest.approx(32.0)
    # Alternating posteriors change more for the same variance: 3 · 2 · 16 = 96.
    assert windowless_objective([[1, 0], [0, 1], [1, 0], [0, 1]]) == pytest.approx(96.0)


def test_objective_excludes_pairs_across_runs():
    # Runs [0, 0 | 1, 1]: the pair (1, 2) with d = ∓0.5 is dropped → Σ d² = 0.08 per column;
    # the variance is still over all four samples.
    assert windowless_objective(P4, groups=[0, 0, 1, 1]) == pytest.approx(2 * 0.08 / VAR4**2)
    assert windowless_objective(P4, groups=["a"] * 4) == pytest.approx(windowless_objective(P4))
    # Every sample its own run: no pairs, J = 0.
    assert windowless_objective(P4, groups=[0, 1, 2, 3]) == 0.0
    with pytest.raises(DataError, match="one run id per sample"):
        windowless_objective(P4, groups=[0, 0, 1])


def test_analytic_gradient_matches_finite_differences():
    rng = np.random.default_rng(3)
    X = rng.standard_normal((60, 3))
    layout = _Layout(3, 3, 0.05)
    theta = 0.3 * rng.standard_normal(layout.size)
    mask = _pair_mask(60, np.repeat([0, 1], 30))

    def f(t):
        return _penalised(t, X, mask, layout)[0]

    g = _penalised(theta, X, mask, layout)[1]
    num = approx_fprime(theta, f, 1e-6)
    np.testing.assert_allclose(g, num, rtol=1e-3, atol=1e-3 * np.abs(num).max())


def test_mass_penalty_pushes_back_a_starved_component():
    # A component that holds almost no posterior mass is penalised far above the plain J.
    X = np.random.default_rng(0).standard_normal((100, 2))
    layout = _Layout(2, 2, 0.05)

    mu = np.array([[0.0, 0.0], [8.0, 8.0]])
    U = np.stack([np.eye(2), np.eye(2)])
    theta = layout.pack(mu, U, [0.5, 0.5])
    P = _posteriors(_log_resp(X, *layout.unpack(theta)[:3])[0])
    assert P[:, 1].mean() < 0.01
    assert _penalised(theta, X, _pair_mask(100, None), layout)[0] > windowless_objective(P) + 1e3


@pytest.mark.parametrize("min_weight", [0.05, 0.2])
def test_one_blob_does_not_collapse(min_weight):
    X = np.random.default_rng(1).standard_normal((300, 2))  # one iid blob: no structure at all
    wc = WindowlessClustering(min_weight=min_weight, random_state=0).fit(X)
    assert wc.means_.shape == (2, 2) and wc.covariances_.shape == (2, 2, 2)
    assert np.all(wc.weights_ >= min_weight - 1e-12)
    assert wc.weights_.sum() == pytest.approx(1.0)
    mass = wc.predict_proba(X).mean(axis=0)
    assert np.all(mass >= 0.8 * min_weight), mass
    assert np.isfinite(wc.objective_) and wc.objective_ > 0
    assert np.all(np.linalg.eigvalsh(wc.covariances_) > 0)
    assert np.all(wc.predict_proba(X).var(axis=0) > 0)


def test_same_random_state_same_fit_and_groups_are_used():
    X, _ = switching_sequence(n_samples=600, mean_stay=20, separation=2.0, noise=(1.0, 2.5),
                              rng=np.random.default_rng(5))
    a = WindowlessClustering(random_state=7).fit(X)
    b = WindowlessClustering(random_state=7).fit(X)
    np.testing.assert_array_equal(a.labels_, b.labels_)
    np.testing.assert_array_equal(a.means_, b.means_)
    np.testing.assert_array_equal(a.covariances_, b.covariances_)
    groups = np.repeat(np.arange(6), 100)
    g = WindowlessClustering(random_state=7).fit(X, groups=groups)
    assert g.objective_ == pytest.approx(windowless_objective(g.predict_proba(X), groups))
    assert g.objective_ != pytest.approx(windowless_objective(g.predict_proba(X)))
    np.testing.assert_array_equal(
        WindowlessClustering(random_state=7).fit_predict(X, groups=groups), g.labels_
    )
    with pytest.raises(DataError, match="one run id per sample"):
        WindowlessClustering().fit(X, groups=groups[:-1])
    with pytest.raises(DataError, match="within-run pairs"):
        WindowlessClustering().fit(X, groups=np.arange(600))


# Fast switching (mean stay 20 samples), means 2 apart on feature 0 with unit noise, and a
# nuisance feature 1 with noise 2.5: the pooled data look like one elongated blob, so EM and
# k-means split along the nuisance axis; the windowless posteriors must persist, so they split
# along feature 0. Pointwise Bayes accuracy here is Φ(1) ≈ 0.84.
SWITCHING = dict(n_samples=2000, mean_stay=20, separation=2.0, noise=(1.0, 2.5))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_windowless_beats_em_on_fast_switching_noisy_sequences(seed):
    X, z = switching_sequence(**SWITCHING, rng=np.random.default_rng(seed))
    acc_wl = best_permutation_accuracy(z, WindowlessClustering(random_state=0).fit_predict(X))
    acc_gmm = best_permutation_accuracy(z, GaussianMixture(2, random_state=0).fit_predict(X))
    acc_km = best_permutation_accuracy(z, KMeans(2, n_init=10, random_state=0).fit_predict(X))
    assert acc_wl > 0.8
    assert acc_wl > acc_gmm + 0.2
    assert acc_wl > acc_km + 0.2


def test_switching_sequence_stays_and_shapes():
    X, z = switching_sequence(n_samples=20000, mean_stay=20, separation=3.0, noise=0.5,
                              rng=np.random.default_rng(0), n_features=3)
    assert X.shape == (20000, 3) and set(np.unique(z)) == {0, 1}
    n_switches = np.count_nonzero(np.diff(z))
    assert 20000 / (n_switches + 1) == pytest.approx(20, rel=0.1)
    np.testing.assert_allclose(X[z == 1].mean(axis=0), [3.0, 0.0, 0.0], atol=0.05)
    np.testing.assert_allclose(X[z == 0].std(axis=0), 0.5, rtol=0.05)
    X2, _ = switching_sequence(n_samples=50, mean_stay=5, separation=1.0, noise=1.0,
                                rng=np.random.default_rng(9))
    X3, _ = switching_sequence(n_samples=50, mean_stay=5, separation=1.0, noise=1.0,
                                rng=np.random.default_rng(9))
    np.testing.assert_array_equal(X2, X3)
    with pytest.raises(ParameterError, match="mean_stay"):
        switching_sequence(n_samples=10, mean_stay=1, separation=1, noise=1,
                           rng=np.random.default_rng())
    with pytest.raises(ParameterError, match="noise"):
        switching_sequence(n_samples=10, mean_stay=5, separation=1, noise=(1, 0),
                           rng=np.random.default_rng())


def test_best_permutation_accuracy_hand_cases():
    assert best_permutation_accuracy([0, 0, 1, 1], [1, 1, 0, 0]) == 1.0
    assert best_permutation_accuracy([0, 0, 1, 1], [1, 1, 0, 1]) == 0.75
    assert best_permutation_accuracy(["a", "b", "c"], [2, 0, 1]) == 1.0
    assert best_permutation_accuracy([0, 0, 0, 0], [0, 1, 0, 1]) == 0.5
    with pytest.raises(DataError):
        best_permutation_accuracy([0, 1], [0])


def test_single_component_is_the_sample_gaussian():
    X = np.random.default_rng(2).normal([1.0, -2.0], [0.5, 3.0], (500, 2))
    wc = WindowlessClustering(n_components=1).fit(X)
    np.testing.assert_allclose(wc.means_[0], X.mean(axis=0))
    np.testing.assert_allclose(wc.covariances_[0], np.cov(X, rowvar=False, bias=True), rtol=1e-4)
    assert wc.objective_ == 0.0 and np.all(wc.labels_ == 0)


@pytest.mark.parametrize(
    ("params", "match"),
    [
        (dict(n_components=0), "n_components"),
        (dict(n_restarts=0), "n_restarts"),
        (dict(max_iter=1.5), "max_iter"),
        (dict(reg_covar=0.0), "reg_covar"),
        (dict(min_weight=0.5), "min_weight"),
        (dict(n_components=4, min_weight=0.25), "min_weight"),
        (dict(refit=1), "refit must be True or False"),
    ],
)
def test_bad_parameters(params, match):
    with pytest.raises(ParameterError, match=match):
        WindowlessClustering(**params).fit(np.random.default_rng(0).standard_normal((20, 2)))


def test_too_few_samples():
    with pytest.raises(DataError, match="n_components=3"):
        WindowlessClustering(n_components=3).fit(np.array([[0.0, 1.0], [1.0, 0.0]]))


def test_textured_sequence_has_two_kinds_in_state_0():
    X, z = switching_sequence(n_samples=20000, mean_stay=20, separation=2.0, noise=0.5,
                              texture=8.0, texture_p=0.3, rng=np.random.default_rng(0))
    high = X[:, 1] > 4.0
    assert high[z == 1].mean() > 0.99  # the rough terrain sits level with the second kind
    assert high[z == 0].mean() == pytest.approx(0.3, abs=0.02)
    assert X[z == 1, 0].mean() == pytest.approx(2.0, abs=0.05)
    with pytest.raises(ParameterError, match="texture_p"):
        switching_sequence(n_samples=10, mean_stay=5, separation=1, noise=1, texture=1,
                           texture_p=1.0, rng=np.random.default_rng(0))
    with pytest.raises(ParameterError, match="n_features >= 2"):
        switching_sequence(n_samples=10, mean_stay=5, separation=1, noise=1, texture=1,
                           n_features=1, rng=np.random.default_rng(0))


def test_temporal_start_finds_the_states_em_misses():
    """On a textured terrain EM splits the kinds of sample; the block start splits the states."""
    from feeler.models.windowless import _block_start

    X, z = switching_sequence(n_samples=2000, mean_stay=20, separation=2.0, noise=1.0,
                              texture=8.0, rng=np.random.default_rng(2))
    Z = (X - X.mean(0)) / X.std(0)
    mask = np.ones(len(X) - 1, dtype=bool)
    mu, U, w = _block_start(Z, mask, 2, 10, 0, 1e-6)
    assert U.shape == (2, 2, 2) and np.allclose(U, np.triu(U)) and w.sum() == pytest.approx(1)
    d = ((Z[:, None, :] - mu[None]) ** 2).sum(-1)  # nearest start mean
    assert best_permutation_accuracy(z, d.argmin(1)) > 0.8
    em = GaussianMixture(2, random_state=0).fit_predict(Z)
    assert best_permutation_accuracy(z, em) < 0.8
    # Blocks never straddle runs: with every pair cut, each sample is a block of its own.
    assert _block_start(Z[:3], np.zeros(2, dtype=bool), 2, 10, 0, 1e-6) is None  # too few


def test_block_parameter():
    X, _ = switching_sequence(n_samples=300, mean_stay=20, separation=3.0, noise=1.0,
                              rng=np.random.default_rng(0))
    with pytest.raises(ParameterError, match="block"):
        WindowlessClustering(block=1).fit(X)
    # One restart each on a textured terrain: the EM start stays in the likelihood's basin (the
    # kinds of sample), the temporal start reaches the terrains.
    X, z = switching_sequence(n_samples=2000, mean_stay=20, separation=2.0, noise=1.0,
                              texture=8.0, rng=np.random.default_rng(2))
    em = WindowlessClustering(n_restarts=1, block=0, random_state=0).fit(X)
    temporal = WindowlessClustering(n_restarts=1, block=10, random_state=0).fit(X)
    assert best_permutation_accuracy(z, em.labels_) < 0.8
    assert best_permutation_accuracy(z, temporal.labels_) > 0.85
    assert temporal.objective_ < em.objective_  # the lower J is the right answer here


def test_refit_keeps_the_split_and_gives_each_gaussian_its_samples_spread():
    X, z = switching_sequence(**SWITCHING, rng=np.random.default_rng(0))
    plain = WindowlessClustering(random_state=0).fit(X)
    refit = WindowlessClustering(random_state=0, refit=True).fit(X)
    # the refit starts from the windowless posteriors: (nearly) the same split ...
    assert best_permutation_accuracy(plain.labels_, refit.labels_) > 0.95
    assert best_permutation_accuracy(z, refit.labels_) > 0.8
    # ... and its Gaussians are the weighted sample moments of the plain fit's posteriors
    P = plain.predict_proba(X)
    for i in range(2):
        w = P[:, i] / P[:, i].sum()
        mu = w @ X
        np.testing.assert_allclose(refit.means_[i], mu, rtol=1e-8)
        cov = (w[:, None] * (X - mu)).T @ (X - mu)
        np.testing.assert_allclose(refit.covariances_[i], cov, rtol=1e-4)
    np.testing.assert_allclose(refit.weights_, P.mean(axis=0), rtol=1e-10)
    assert not np.allclose(plain.covariances_, refit.covariances_, rtol=1e-3)


def test_slow_start_finds_the_slowly_switching_feature_among_noisy_ones():
    """Feature 0 carries the state; feature 1 takes one of two far-apart values at random at
    every sample (an impact or not). k-means splits feature 1's kinds; the slowest direction
    is the state."""
    from feeler.models.windowless import _slow_start

    rng = np.random.default_rng(3)
    X, z = switching_sequence(n_samples=1500, mean_stay=25, separation=2.0, noise=(0.7, 0.3),
                              rng=rng)
    X[:, 1] += 4.0 * (rng.random(len(X)) < 0.5)
    Z = (X - X.mean(0)) / X.std(0)
    mask = np.ones(len(X) - 1, dtype=bool)
    mu, U, w = _slow_start(Z, mask, 2, 0, 1e-6)
    assert U.shape == (2, 2, 2) and w.sum() == pytest.approx(1)
    nearest = np.abs(Z[:, :1] - mu[None, :, 0]).argmin(1)  # nearest start mean on feature 0
    assert best_permutation_accuracy(z, nearest) > 0.9
    km = KMeans(2, n_init=3, random_state=0).fit_predict(Z)
    assert best_permutation_accuracy(z, km) < 0.7


def _rod_sequence(scaling, pca, window_s=0.25):
    """The rod over computer room / carpet, stays of 1.5–5 s (the benchmark's seed 100)."""
    from feeler.experiments.clustering import recording_switching_data
    from feeler.experiments.switching import switching_pair_sequence

    pair = ("computer_room", "carpet")
    rec = switching_pair_sequence(pair, seed=np.random.SeedSequence([100, 0]), n_stays=12)
    X, z, _ = recording_switching_data(rec, classes=pair, window_s=window_s, pca=pca,
                                       scaling=scaling)
    return X, z


def test_fast_switching_rod_pair_at_chance_before_now_separated():
    """Issue 24: on computer room / carpet at 0.25 s windows the paper's pipeline (raw features
    standardised, two principal components) leaves the windowless method at chance — the two
    components are the heavy tails' directions, not the terrains'. Signed-log scaling with all
    eight features kept separates them, and windowless-hmm keeps what the windowless fit found.
    """
    from feeler.models import WindowlessHMM

    X_old, z_old = _rod_sequence("standard", 2)
    old = WindowlessClustering(random_state=100).fit(X_old)
    assert best_permutation_accuracy(z_old, old.labels_) < 0.65
    X, z = _rod_sequence("log", "auto")
    assert X.shape[1] == 8  # one channel of paper-8: every feature kept
    hmm = WindowlessHMM(random_state=100).fit(X)
    wl = best_permutation_accuracy(z, hmm.windowless_labels_)
    assert wl > 0.9
    assert best_permutation_accuracy(z, hmm.labels_) >= wl - 0.01
    em = GaussianMixture(2, covariance_type="full", n_init=5, random_state=100).fit_predict(X)
    assert best_permutation_accuracy(z, em) < 0.75  # EM on the same features splits the tails
