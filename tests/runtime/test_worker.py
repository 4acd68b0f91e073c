"""The classifier worker and its lean single-window scorers."""

from __future__ import annotations

import numpy as np
import pytest

from feeler.errors import DataError, ParameterError
from feeler.models import StationaryNaiveBayes, TrainedModel, make_model
from feeler.models.family import feeler_model
from feeler.runtime.lean import compile_window_scorer
from feeler.runtime.ring import RingReader, RingWriter
from feeler.runtime.worker import ClassifierWorker


def two_textures(rng, n=40, w=200):
    X = np.concatenate([rng.normal(0, 1, (n, 2, w)), rng.normal(0.5, 3, (n, 2, w))])
    y = np.repeat(["vinyl", "rough_carpet"], n)
    return X, y


@pytest.mark.parametrize("use_differences", [False, True])
def test_the_naive_bayes_scorer_is_predict_log_likelihood(rng, use_differences):
    X, y = two_textures(rng)
    nb = StationaryNaiveBayes(n_bins=32, use_differences=use_differences).fit(X, y)
    score, kind = compile_window_scorer(nb)
    assert kind == "naive-bayes"
    got = np.array([score(np.ascontiguousarray(x, dtype=np.float32)) for x in X[::7]])
    ref = nb.predict_log_likelihood(X[::7].astype(np.float32))
    np.testing.assert_allclose(got, ref, rtol=1e-10)


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
@pytest.mark.parametrize("pca", [None, 3])
def test_the_mlp_scorer_is_predict_log_proba(rng, pca):
    X, y = two_textures(rng, n=30, w=400)
    y = np.where(np.arange(len(y)) % 3 == 0, "tiles", y)  # three classes: softmax output
    model = make_model("mlp", channels=("wx", "wy"), pca=pca, random_state=0).fit(X, y)
    score, kind = compile_window_scorer(model)
    assert kind == "mlp"
    got = np.array([score(x) for x in X[::5]])
    np.testing.assert_allclose(got, model.predict_log_proba(X[::5]), rtol=1e-9, atol=1e-9)
    two = make_model("mlp", channels=("wx", "wy"), random_state=0).fit(X[:60], y[:60])
    s2, _ = compile_window_scorer(two)  # two classes: the logistic output
    np.testing.assert_allclose(s2(X[1]), two.predict_log_proba(X[1:2])[0], atol=1e-9)


@pytest.mark.parametrize(("n_classes", "n_samples"), [(2, 400), (3, 200)])
def test_the_feeler_scorer_is_its_log_proba(rng, n_classes, n_samples):
    X, y = two_textures(rng, n=30, w=n_samples)
    if n_classes == 3:  # softmax outputs; 200 samples: no multiscale block
        y = np.where(np.arange(len(y)) % 3 == 0, "tiles", y)
    model = make_model("feeler", channels=("wx", "wy"), random_state=0).fit(X, y)
    assert model[0].multiscale_ == (n_samples >= 256)
    score, kind = compile_window_scorer(model)
    assert kind == "feeler"
    windows = [np.ascontiguousarray(x, dtype=np.float32) for x in X[::5]]
    got = np.array([score(x) for x in windows])
    # one window at a time on both sides: the logistic regression's float32 product rounds
    # differently for one row and for many
    ref = np.log(np.maximum(np.concatenate([model.predict_proba(x[None]) for x in windows]),
                            1e-300))
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_the_feeler_model_with_its_dilated_block_is_scored_compiled(rng):
    X, y = two_textures(rng, n=30, w=400)
    model = feeler_model(channels=("wx", "wy"), random_state=0, dilated="auto").fit(X, y)
    assert model[0].extra_ is not None  # 400 samples: the block is in
    score, kind = compile_window_scorer(model)
    assert kind == "feeler"
    got = np.array([score(x) for x in X[::5]])
    # one window at a time on both sides (the float32 product rounds by batch size)
    ref = np.log(np.maximum(np.concatenate([model.predict_proba(x[None]) for x in X[::5]]),
                            1e-300))
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12)


def test_other_estimators_go_through_sklearn(rng):
    X, y = two_textures(rng, n=20)
    model = make_model("forest", channels=("wx", "wy"), random_state=0).fit(X, y)
    score, kind = compile_window_scorer(model)
    assert kind == "sklearn"
    assert np.isclose(np.exp(score(X[0])).sum(), 1.0)


def test_the_worker_scores_the_latest_window_once_per_new_data(rng):
    X, y = two_textures(rng)
    nb = StationaryNaiveBayes(n_bins=32).fit(X, y)
    tm = TrainedModel(nb, window_s=0.1, rate_hz=2000.0, channels=("wx", "wy"),
                      classes=tuple(nb.classes_))
    with RingWriter(2, 1000, rate_hz=2000.0) as w, RingReader(w.name) as r:
        worker = ClassifierWorker(tm, r)
        assert worker.window == 200 and worker.step() is None  # nothing yet
        block = np.concatenate([X[0], X[-1]], axis=1)  # vinyl, then rough carpet
        w.write(block[:, :250])
        first = worker.step()
        assert worker.step() is None  # no new samples: no second result
        w.write(block[:, 250:])
        second = worker.step()
    assert (first["start_sample"], first["end_sample"]) == (50, 250)
    assert (second["end_sample"], second["end_s"]) == (400, 0.2)
    np.testing.assert_allclose(
        second["loglik"], nb.predict_log_likelihood(X[-1:].astype(np.float32))[0], rtol=1e-10)
    assert second["label"] == "rough_carpet" and second["seq"] == 1
    assert second["published_ns"] >= second["sample_time_ns"]


def test_a_model_that_does_not_fit_the_ring_is_refused(rng):
    X, y = two_textures(rng, n=5)
    nb = StationaryNaiveBayes(n_bins=8).fit(X, y)
    tm = TrainedModel(nb, window_s=1.0, rate_hz=2000.0, channels=("wx", "wy"),
                      classes=tuple(nb.classes_))
    with RingWriter(2, 1000, rate_hz=2000.0) as w, RingReader(w.name) as r:
        with pytest.raises(ParameterError, match="does not fit"):
            ClassifierWorker(tm, r)
    with RingWriter(1, 4000, rate_hz=2000.0) as w, RingReader(w.name) as r:
        with pytest.raises(DataError, match="channel"):
            ClassifierWorker(tm, r)
    with RingWriter(2, 4000, rate_hz=4000.0) as w, RingReader(w.name) as r:
        with pytest.raises(DataError, match="Hz"):
            ClassifierWorker(tm, r)


def test_a_smoothing_worker_follows_its_smoother_and_keeps_the_per_window_result(rng):
    from feeler.models import CausalSmoother

    X, y = two_textures(rng)
    nb = StationaryNaiveBayes(n_bins=32).fit(X, y)
    tm = TrainedModel(nb, window_s=0.1, rate_hz=2000.0, channels=("wx", "wy"),
                      classes=tuple(nb.classes_))
    ref = CausalSmoother(2, 0.05)
    with RingWriter(2, 4000, rate_hz=2000.0) as w, RingReader(w.name) as r:
        worker = ClassifierWorker(tm, r, smooth_switch_rate=0.05)
        results = []
        for i in (0, 1, 2, -1):  # three vinyl windows, then one rough carpet
            w.write(X[i])
            results.append(worker.step())
        with pytest.raises(ParameterError, match="switch_rate"):
            ClassifierWorker(tm, r, smooth_switch_rate=1.5)
    for res in results:
        ll = np.asarray(res["loglik"])
        p = np.exp(ll - ll.max())
        np.testing.assert_allclose(res["smoothed"], ref.update(p / p.sum()), rtol=1e-12)
        assert res["smoothed_label"] == res["classes"][int(np.argmax(res["smoothed"]))]
    assert [res["smoothed_label"] for res in results[:3]] == ["vinyl"] * 3
    assert results[-1]["label"] == "rough_carpet"  # the per-window result is unchanged
