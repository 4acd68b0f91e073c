"""``feeler whisker distance``, ``dataset synth --preset crunchbot2011`` and naive Bayes."""

from __future__ import annotations

import json

import numpy as np

from feeler.cli import main
from feeler.signals import load_dataset


def test_whisker_distance_json_contract(tmp_path):
    out = tmp_path / "d.json"
    assert main(["whisker", "distance", "--whiskers", "3", "--seed", "1", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert set(d["std_error_mm"]) >= {"1", "2", "3", "combined"}
    assert "4" not in d["std_error_mm"]
    assert d["combined"] == d["std_error_mm"]["combined"]
    assert all(0 < d["std_error_mm"][k] < 20 for k in ("1", "2", "3", "combined"))
    assert d["model"] == "line" and d["n_whiskers"] == 3


def test_whisker_distance_mechanics_differs_from_line(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    main(["whisker", "distance", "--json", str(a)])
    main(["whisker", "distance", "--model", "mechanics", "--json", str(b)])
    la, lb = json.loads(a.read_text()), json.loads(b.read_text())
    assert lb["model"] == "mechanics"
    assert lb["std_error_mm"]["1"] != la["std_error_mm"]["1"]


def test_whisker_distance_bad_count_is_an_error(capsys):
    assert main(["whisker", "distance", "--whiskers", "0"]) == 2
    assert "n_whiskers" in capsys.readouterr().err


def test_dataset_synth_crunchbot_then_evaluate_naive_bayes(tmp_path):
    root = tmp_path / "cb"
    rc = main(["dataset", "synth", "--preset", "crunchbot2011", "--out", str(root),
               "--seconds-per-class", "9", "--runs-per-class", "3", "--whiskers", "2"])
    assert rc == 0
    ds = load_dataset(root / "textures")
    assert ds.classes == ["rough_carpet", "smooth_carpet", "vinyl"]
    assert ds.channels == ("wx", "wy") and ds.rate_hz == 2000.0
    assert ds.runs_per_class() == {c: 3 for c in ds.classes}
    with np.load(root / "contacts.npz") as z:
        assert z["X"].shape[:2] == (2 * 6 * 5, 2)
        assert z["r_mm"].min() == 90.0 and z["r_mm"].max() == 140.0
        assert set(z["whisker_id"].tolist()) == {0, 1}

    out = tmp_path / "eval.json"
    rc = main(["evaluate", "--data", str(root / "textures"), "--model", "naive-bayes",
               "--window-s", "0.1", "--splits", "3", "--no-progress", "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["model"] == "naive-bayes" and d["protocol"] == "runs"
    assert sorted(d["classes"]) == ["rough_carpet", "smooth_carpet", "vinyl"]
    assert d["accuracy_mean"] > 0.5  # chance is 1/3


def test_whisker_distance_elastica_end_to_end(tmp_path):
    out = tmp_path / "e.json"
    assert main(["whisker", "distance", "--whiskers", "2", "--whisker-law", "elastica",
                 "--model", "mechanics", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["whisker_law"] == "elastica" and d["config"]["whisker_law"] == "elastica"
    assert 0 < d["combined"] < 20
    ref = tmp_path / "c.json"
    main(["whisker", "distance", "--whiskers", "2", "--model", "mechanics", "--json", str(ref)])
    assert json.loads(ref.read_text())["combined"] != d["combined"]


def test_whisker_distance_cross_law_prints_and_writes_the_table(tmp_path, capsys):
    out = tmp_path / "x.json"
    assert main(["whisker", "distance", "--whiskers", "2", "--cross-law", "--json",
                 str(out)]) == 0
    text = capsys.readouterr().out
    assert "mechanics, elastica" in text and "test elastica" in text
    d = json.loads(out.read_text())
    assert d["experiment"] == "distance_laws"
    assert set(d["cells"]["line"]["elastica"]) == {"cantilever", "elastica"}


def test_whisker_law_must_be_known(capsys):
    assert main(["whisker", "distance", "--whisker-law", "beam"]) == 2
    err = capsys.readouterr().err
    assert "whisker_law" in err and "cantilever, elastica" in err
    assert main(["whisker", "distance", "--cross-law", "--whisker-law", "elastica"]) == 2


def test_dataset_synth_crunchbot_elastica_contacts(tmp_path, capsys):
    roots = {}
    for law in ("cantilever", "elastica"):
        roots[law] = tmp_path / law
        assert main(["dataset", "synth", "--preset", "crunchbot2011", "--out", str(roots[law]),
                     "--seconds-per-class", "3", "--runs-per-class", "2", "--whiskers", "1",
                     "--whisker-law", law]) == 0
    manifest = json.loads((roots["elastica"] / "manifest.json").read_text())
    assert manifest["whisker_law"] == "elastica"
    with np.load(roots["cantilever"] / "contacts.npz") as a, \
            np.load(roots["elastica"] / "contacts.npz") as b:
        assert np.array_equal(a["r_mm"], b["r_mm"])
        assert not np.array_equal(a["X"], b["X"])  # same draws, another law
    assert main(["dataset", "synth", "--preset", "crunchbot2011", "--out",
                 str(tmp_path / "bad"), "--whisker-law", "beam"]) == 2
    assert "whisker_law" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
