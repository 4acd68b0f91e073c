"""Clustering methods on time-ordered sequences: contracts, metrics, runs, the switching regime."""

import warnings

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.evaluation import best_permutation_accuracy
from feeler.evaluation.clustering import cluster_sequence, compare_methods
from feeler.experiments.clustering import dataset_switching_data, recording_switching_data
from feeler.models import CLUSTERERS
from feeler.models.sequence_clustering import run_lengths, window_features
from feeler.signals import load_dataset
from feeler.synth import switching_data

METHODS = [
    "windowless", "windowless-linear", "windowless-knn", "windowless-hmm", "gmm", "kmeans", "hmm",
    "window",
]
BOREALTC = "tests/data/borealtc-mini"


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hmmlearn / sklearn convergence chatter
        yield


def two_blobs(seed=0):
    """Stays of 50 samples alternating between blobs 10 apart (noise 0.5), two runs of 200."""
    rng = np.random.default_rng(seed)
    z = np.repeat(np.arange(8) % 2, 50)
    X = np.c_[10.0 * z, np.zeros_like(z)] + 0.5 * rng.standard_normal((400, 2))
    groups = np.repeat(["run0", "run1"], 200)
    return X, z, groups


def test_registry_holds_the_eight_methods():
    assert CLUSTERERS.names() == sorted(METHODS)


@pytest.mark.parametrize("method", METHODS)
def test_each_method_finds_two_clean_blobs(method):
    X, z, groups = two_blobs()
    labels, seconds = cluster_sequence(X, method=method, k=2, groups=groups, seed=0)
    assert labels.shape == (400,)
    assert sorted(np.unique(labels).tolist()) == [0, 1]
    assert seconds > 0
    (row,) = compare_methods(X, z, methods=[method], k=2, groups=groups, seed=0)
    assert row["accuracy"] == 1.0
    assert row["ari"] == pytest.approx(1.0)


class _Fixed:
    """A clusterer that returns given labels."""

    def __init__(self, labels):
        self.labels = labels

    def fit_predict(self, X, groups=None):
        return self.labels


def test_metrics_on_a_hand_case(monkeypatch):
    z = np.array([0, 0, 1, 1, 1, 1])
    outputs = {"swapped": 1 - z, "one-off": np.array([1, 1, 0, 0, 0, 1])}
    for name, out in outputs.items():
        monkeypatch.setitem(CLUSTERERS._items, name, lambda k, rs, _o=out: _Fixed(_o))
    X = np.zeros((6, 1))
    X[:, 0] = np.arange(6)
    swapped, one_off = compare_methods(X, z, methods=["swapped", "one-off"], k=2)
    assert swapped["accuracy"] == 1.0 and swapped["ari"] == pytest.approx(1.0)
    assert one_off["accuracy"] == pytest.approx(5 / 6)
    # pairs: Σ C(n_ij, 2) = 4, rows 7, columns 6, C(6, 2) = 15 ⇒ (4 − 2.8) / (6.5 − 2.8) = 12/37
    assert one_off["ari"] == pytest.approx(12 / 37)
    assert {"method", "k", "n_samples", "accuracy", "ari", "seconds"} <= set(one_off)


class _Collapses:
    def fit_predict(self, X, groups=None):
        raise DataError("hmm: EM degenerated on 6 samples with k=2 (a state's covariance "
                        "collapsed)")


def test_a_method_that_cannot_fit_is_raised_or_recorded(monkeypatch):
    z = np.array([0, 0, 1, 1, 1, 1])
    monkeypatch.setitem(CLUSTERERS._items, "swapped", lambda k, rs: _Fixed(1 - z))
    monkeypatch.setitem(CLUSTERERS._items, "collapses", lambda k, rs: _Collapses())
    X = np.arange(6.0)[:, None]
    with pytest.raises(DataError, match="EM degenerated"):
        compare_methods(X, z, methods=["collapses", "swapped"], k=2)
    bad, good = compare_methods(X, z, methods=["collapses", "swapped"], k=2, on_error="record")
    assert bad["accuracy"] is None and bad["ari"] is None and "EM degenerated" in bad["error"]
    assert bad["n_samples"] == 6 and good["accuracy"] == 1.0  # the others still run
    with pytest.raises(ParameterError, match="on_error"):
        compare_methods(X, z, methods=["swapped"], k=2, on_error="ignore")


def test_run_lengths_sum_to_n_and_split_at_every_change():
    assert run_lengths(["a", "a", "b", "b", "b", "a"], 6).tolist() == [2, 3, 1]
    assert run_lengths(None, 7).tolist() == [7]
    g = np.random.default_rng(0).integers(3, size=100)
    lengths = run_lengths(g, 100)
    assert lengths.sum() == 100
    assert len(lengths) == 1 + int(np.sum(g[1:] != g[:-1]))
    with pytest.raises(DataError, match="one run id per sample"):
        run_lengths([0, 1], 3)


def test_hmm_gets_one_sequence_per_run(monkeypatch):
    import hmmlearn.hmm

    seen = []

    class Spy(hmmlearn.hmm.GaussianHMM):
        def fit(self, X, lengths=None):
            seen.append(("fit", list(lengths)))
            return super().fit(X, lengths)

        def predict(self, X, lengths=None):
            seen.append(("predict", list(lengths)))
            return super().predict(X, lengths)

    monkeypatch.setattr(hmmlearn.hmm, "GaussianHMM", Spy)
    X, _, _ = two_blobs()
    groups = np.repeat(["a", "b", "c"], [150, 130, 120])
    cluster_sequence(X, method="hmm", k=2, groups=groups, seed=0, n_init=2)
    assert seen == [("fit", [150, 130, 120])] * 2 + [("predict", [150, 130, 120])]


def test_window_features_by_hand():
    X = np.arange(6.0)[:, None]
    F, block = window_features(X, window=3)
    np.testing.assert_allclose(F, [[1.0, 0.5 * np.log(2 / 3)], [4.0, 0.5 * np.log(2 / 3)]])
    assert block.tolist() == [0, 0, 0, 1, 1, 1]
    # Runs of 4 and 2: the one-sample tail of the first run joins its previous block.
    F, block = window_features(X, window=3, groups=[0, 0, 0, 0, 1, 1])
    np.testing.assert_allclose(F, [[1.5, 0.5 * np.log(1.25)], [4.5, np.log(0.5)]])
    assert block.tolist() == [0, 0, 0, 0, 1, 1]


@pytest.mark.parametrize("method", ["windowless", "hmm", "window", "gmm"])
def test_same_seed_same_labels(method):
    X, _, groups = switching_data(seed=3, n_samples=300)
    a, _ = cluster_sequence(X, method=method, groups=groups, seed=5)
    b, _ = cluster_sequence(X, method=method, groups=groups, seed=5)
    np.testing.assert_array_equal(a, b)


def test_bad_input_is_refused_helpfully():
    X, _, _ = two_blobs()
    with pytest.raises(ParameterError, match="valid names: gmm, hmm, kmeans, window, windowless"):
        cluster_sequence(X, method="spectral")
    with pytest.raises(ParameterError, match="k must be"):
        cluster_sequence(X, method="gmm", k=0)
    with pytest.raises(DataError, match="one run id per sample"):
        cluster_sequence(X, method="gmm", groups=np.zeros(3))
    with pytest.raises(ParameterError, match="window must be"):
        cluster_sequence(X, method="window", window=1)
    with pytest.raises(DataError, match="NaN"):
        cluster_sequence(np.full((10, 2), np.nan), method="gmm")


# Measured on SWITCHING (2000 samples, seeds 0–5, accuracy): windowless 0.80–0.86, gmm
# 0.51–0.54, kmeans 0.50–0.51, window (10-sample blocks, mean + log σ) 0.83–0.90, hmm (5 EM
# starts) 0.96–0.97 — the HMM, whose model is exactly this Markov chain, wins; with one EM start
# it found the split on only 3 of 6 seeds. Only the robust ordering is asserted: windowless
# over the methods that pool the samples.
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_windowless_beats_gmm_and_kmeans_on_fast_switching(seed):
    X, z, groups = switching_data(seed=seed, n_samples=1000)
    rows = {r["method"]: r for r in compare_methods(
        X, z, methods=["windowless", "gmm", "kmeans"], groups=groups, seed=0)}
    assert rows["windowless"]["accuracy"] > 0.8
    assert rows["windowless"]["accuracy"] > rows["gmm"]["accuracy"] + 0.2
    assert rows["windowless"]["accuracy"] > rows["kmeans"]["accuracy"] + 0.2
    assert rows["windowless"]["ari"] > rows["gmm"]["ari"] + 0.2


def test_recording_switching_data_shapes_and_truth():
    from feeler.synth import synth_rod_sequence

    rec = synth_rod_sequence([("grass", 1.0), ("paving", 1.5), ("grass", 1.0)], rng=0)
    X, z, groups = recording_switching_data(rec, classes=["grass", "paving"], window_s=0.25)
    assert X.shape == (14, 2) and z.shape == groups.shape == (14,)
    assert z.tolist() == [0] * 4 + [1] * 6 + [0] * 4
    assert len(set(groups.tolist())) == 1
    with pytest.raises(DataError, match="not in classes"):
        recording_switching_data(rec, classes=["grass", "wood"], window_s=0.25)


def test_dataset_switching_data_interleaves_runs():
    ds = load_dataset(BOREALTC)
    X, z, groups = dataset_switching_data(ds, classes=["ICE", "SNOW"], window_s=0.5, pca=2)
    assert X.shape == (240, 2)
    runs = [g for i, g in enumerate(groups) if i == 0 or g != groups[i - 1]]
    assert runs == ["ICE/00", "SNOW/06", "ICE/10", "SNOW/11"]
    assert run_lengths(groups, 240).tolist() == [60, 60, 60, 60]
    assert z.tolist() == [0] * 60 + [1] * 60 + [0] * 60 + [1] * 60
    with pytest.raises(DataError, match="not in the dataset"):
        dataset_switching_data(ds, classes=["ICE", "LAVA"], window_s=0.5)
    with pytest.raises(ParameterError, match="distinct"):
        dataset_switching_data(ds, classes=["ICE"], window_s=0.5)


@pytest.mark.parametrize("seed", [0, 1])
def test_windowless_beats_em_and_the_hmm_on_a_textured_terrain(seed):
    """The regime of the windowless method: the likelihood's best split is not the terrains."""
    X, z, g = switching_data(seed=seed, preset="synthetic-textured")
    acc = {r["method"]: r["accuracy"]
           for r in compare_methods(X, z, methods=["windowless", "gmm", "hmm"], groups=g, seed=0)}
    assert acc["windowless"] > 0.85
    assert acc["windowless"] > acc["gmm"] + 0.05
    assert acc["windowless"] > acc["hmm"] + 0.05


def test_unknown_synthetic_preset():
    with pytest.raises(ParameterError, match="synthetic-textured"):
        switching_data(preset="synthetic-nope")


def test_windowless_start_keeps_the_hmm_on_the_terrains():
    """windowless-hmm: the HMM's context on Gaussian switching, the windowless basin on texture."""
    methods = ["windowless", "windowless-hmm", "hmm"]
    X, z, g = switching_data(seed=0, preset="synthetic-textured")
    tex = {r["method"]: r["accuracy"]
           for r in compare_methods(X, z, methods=methods, groups=g, seed=0)}
    assert tex["windowless-hmm"] > tex["windowless"] + 0.03
    assert tex["windowless-hmm"] > tex["hmm"] + 0.1
    X, z, g = switching_data(seed=0, preset="synthetic-switching")
    gau = {r["method"]: r["accuracy"]
           for r in compare_methods(X, z, methods=methods, groups=g, seed=0)}
    assert gau["windowless-hmm"] > gau["windowless"] + 0.05
    assert gau["windowless-hmm"] >= gau["hmm"] - 0.01


def test_windowless_hmm_counts_no_switch_across_runs(monkeypatch):
    """The starting transition matrix comes from switches within runs only."""
    from hmmlearn.hmm import GaussianHMM

    from feeler.models import sequence_clustering as mod

    seen = {}
    real_fit = GaussianHMM.fit

    def spy(self, X, lengths=None):
        seen["transmat"] = self.transmat_.copy()
        seen["lengths"] = list(lengths)
        return real_fit(self, X, lengths)

    monkeypatch.setattr(GaussianHMM, "fit", spy)
    X = np.r_[np.zeros((50, 2)), np.full((50, 2), 10.0)] + np.random.default_rng(0).normal(
        size=(100, 2))
    labels = np.repeat([0, 1], 50)  # one class per run: no switch inside a run
    hmm = mod._sticky_hmm_from_labels(X, labels, 2, np.array([50, 50]), 0, mod.HMM_DEFAULTS)
    out = hmm.predict(X, [50, 50])
    assert seen["lengths"] == [50, 50]
    assert seen["transmat"][0, 0] == pytest.approx(1 - 1e-3)  # the floor: no switch seen
    assert best_permutation_accuracy(labels, out) == 1.0


def test_windowless_hmm_refinements():
    """``transitions`` keeps the emissions of the windowless split, ``full`` lets Baum–Welch
    move them, ``select`` keeps the one of lower windowless objective — on Gaussian HMM data
    the free refinement, whose states the sequence stays in."""
    from feeler.models import WindowlessHMM

    X, z, _ = switching_data(seed=4, preset="synthetic-switching", n_samples=800)
    t = WindowlessHMM(refine="transitions", random_state=4).fit(X)
    labels = t.windowless_labels_
    for c in range(2):  # emissions: the moments of the windowless classes, unchanged
        np.testing.assert_allclose(t.means_[c], X[labels == c].mean(axis=0), rtol=1e-8)
    assert t.refinement_ == "transitions" and np.diag(t.transmat_).min() > 0.8
    s = WindowlessHMM(random_state=4).fit(X)
    assert set(s.candidate_labels_) == {"transitions", "full"}
    objectives = s.candidate_objectives_
    assert s.refinement_ == min(objectives, key=objectives.get) == "full"
    np.testing.assert_array_equal(s.labels_, s.candidate_labels_["full"])
    assert best_permutation_accuracy(z, s.labels_) > best_permutation_accuracy(z, labels)
    with pytest.raises(ParameterError, match="refine"):
        WindowlessHMM(refine="emissions").fit(X)
