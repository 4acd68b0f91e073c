"""Saving and loading models with skops."""

import numpy as np
import pytest
import skops.io as sio

from feeler.errors import DataError
from feeler.models import TrainedModel, load_model, make_model, save_model


class _Untrusted:
    """A type no model file should hold."""

    def __init__(self):
        self.payload = 1


@pytest.fixture
def trained(rng):
    X = np.concatenate([rng.normal(0, 0.1, (20, 1, 64)), rng.normal(0, 1.0, (20, 1, 64))])
    y = np.array(["quiet"] * 20 + ["loud"] * 20)
    model = make_model("mlp", channels=["az"], pca=2, random_state=0).fit(X, y)
    info = {"features": "paper8", "n_windows": 40}
    return TrainedModel(model, 0.64, 100.0, ("az",), ("loud", "quiet"), info), X


def test_round_trip_gives_identical_predictions(tmp_path, trained):
    model, X = trained
    path = save_model(tmp_path / "m.skops", model)
    back = load_model(path)
    np.testing.assert_array_equal(back.estimator.predict(X), model.estimator.predict(X))
    np.testing.assert_array_equal(back.estimator.predict_proba(X), model.estimator.predict_proba(X))
    assert (back.window_s, back.rate_hz) == (0.64, 100.0)
    assert back.channels == ("az",) and back.classes == ("loud", "quiet")
    assert back.info == {"features": "paper8", "n_windows": 40}
    np.testing.assert_array_equal(
        back.estimator.named_steps["features"].thresholds_,
        model.estimator.named_steps["features"].thresholds_,
    )


def test_missing_and_corrupt_files(tmp_path, trained):
    with pytest.raises(DataError, match=r"nope\.skops: no such model file"):
        load_model(tmp_path / "nope.skops")
    (tmp_path / "junk.skops").write_bytes(b"PK\x03\x04 this is not a zip archive" * 4)
    with pytest.raises(DataError, match=r"junk\.skops: not a readable skops model file"):
        load_model(tmp_path / "junk.skops")
    good = save_model(tmp_path / "good.skops", trained[0]).read_bytes()
    (tmp_path / "cut.skops").write_bytes(good[: len(good) // 2])
    with pytest.raises(DataError, match=r"cut\.skops: not a readable skops model file"):
        load_model(tmp_path / "cut.skops")


def test_files_that_are_not_feeler_models(tmp_path):
    sio.dump({"format": "something-else"}, tmp_path / "other.skops")
    with pytest.raises(DataError, match="not a feeler model file"):
        load_model(tmp_path / "other.skops")
    sio.dump({"format": "feeler-model/1", "estimator": _Untrusted()}, tmp_path / "evil.skops")
    with pytest.raises(DataError, match=r"untrusted types, refusing to load: \[.*_Untrusted"):
        load_model(tmp_path / "evil.skops")
