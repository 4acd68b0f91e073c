"""``feeler cluster``: the JSON contract and the error messages."""

import argparse
import json
import warnings

import numpy as np
import pytest

from feeler.cli import cluster
from feeler.errors import ParameterError

BOREALTC = "tests/data/borealtc-mini"


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def run(argv):
    p = argparse.ArgumentParser()
    sub = p.add_subparsers()
    cluster.register(sub)
    args = p.parse_args(["cluster", *argv])
    return args.func(args)


def test_synthetic_switching_json(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert run(["--data", "synthetic-switching", "--method", "gmm", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert {"accuracy", "ari", "seconds", "method", "k", "n_windows"} <= set(d)
    assert d["method"] == "gmm" and d["k"] == 2 and d["n_windows"] == 2000
    assert 0.5 <= d["accuracy"] <= 1.0 and d["seconds"] > 0
    assert "accuracy" in capsys.readouterr().out


def test_synthetic_textured_json(tmp_path):
    out = tmp_path / "r.json"
    assert run(["--data", "synthetic-textured", "--method", "kmeans", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["data"] == "synthetic-textured" and d["synthetic"]["texture"] == 8.0


def test_borealtc_two_classes_json(tmp_path):
    out = tmp_path / "r.json"
    rc = cluster.main(["--data", BOREALTC, "--classes", "ICE,SNOW", "--window-s", "0.5",
                       "--method", "hmm", "--give-runs", "--json", str(out)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["n_windows"] == 240 and d["k"] == 2 and d["n_runs"] == 4
    assert d["classes"] == ["ICE", "SNOW"] and d["pca"] == "auto" and d["n_features"] == 2
    assert d["scaling"] == "log"
    assert d["side_information"] == ["runs"] and d["sequence"] == "interleaved runs"
    assert d["accuracy"] > 0.9  # measured 0.975 (seed 0); gmm on the same data 0.70
    assert -1.0 <= d["ari"] <= 1.0


def test_pca_auto_keeps_one_channels_features_and_bad_values_are_refused(tmp_path, capsys):
    from feeler.experiments.clustering import pca_components

    assert pca_components("auto", 8) is None and pca_components("auto", 9) == 2
    assert pca_components(3, 8) == 3 and pca_components(0, 48) is None
    with pytest.raises(ParameterError, match="pca must be <= 8"):
        pca_components(9, 8)
    assert cluster.main(["--data", BOREALTC, "--window-s", "0.5", "--method", "gmm",
                         "--pca", "many"]) == 2
    assert "expected 'auto' or an integer" in capsys.readouterr().err
    assert cluster.main(["--data", BOREALTC, "--window-s", "0.5", "--method", "gmm",
                         "--scaling", "minmax"]) == 2


def test_window_method_records_its_window(tmp_path):
    out = tmp_path / "r.json"
    assert cluster.main(["--data", BOREALTC, "--classes", "ICE,SNOW", "--window-s", "0.5",
                         "--method", "window", "--stat-window", "6", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["stat_window"] == 6


def test_unknown_method_lists_the_valid_ones(capsys):
    with pytest.raises(ParameterError, match="valid names: gmm, hmm, kmeans, window, windowless"):
        run(["--data", "synthetic-switching", "--method", "spectral"])
    assert cluster.main(["--data", "synthetic-switching", "--method", "spectral"]) == 2
    assert "windowless" in capsys.readouterr().err


def test_path_needs_a_window_length():
    with pytest.raises(ParameterError, match="window_s is required"):
        run(["--data", BOREALTC, "--method", "gmm"])


def test_repeats_average_over_seeds(tmp_path):
    out = tmp_path / "r.json"
    assert run(["--data", "synthetic-switching", "--method", "kmeans", "--repeats", "3",
                "--seed", "4", "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    accs = [r["accuracy"] for r in d["per_seed"]]
    assert [r["seed"] for r in d["per_seed"]] == [4, 5, 6]
    assert d["accuracy"] == pytest.approx(np.mean(accs)) and d["accuracy_std"] >= 0
    assert len(set(accs)) > 1  # new sequences, not one sequence three times
    with pytest.raises(ParameterError, match="repeats must be"):
        run(["--data", "synthetic-switching", "--method", "kmeans", "--repeats", "0"])
