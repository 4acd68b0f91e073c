"""One small cell of each published experiment, rerun and held to its committed record.

The records in ``docs/results/`` come from long runs (``make results``); here the first seed,
trial or split of each is rerun and must give the record's number (tolerances stated per
test: exact where the computation is deterministic on one machine, a small margin where BLAS
threading may change the last digits).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _record(rel: str) -> dict:
    p = ROOT / "docs" / "results" / rel
    if not p.is_file():
        pytest.skip(f"{rel} is not committed")
    return json.loads(p.read_text())


@pytest.mark.slow
def test_clustering_first_seed_matches_its_record():
    from feeler.experiments.clustering import ClusterConfig, run_cell

    rec = _record("clustering/synthetic-textured_windowless.json")
    got = run_cell(ClusterConfig(data="synthetic-textured", method="windowless", seed=0))
    assert got.numbers["accuracy"] == pytest.approx(rec["per_seed"][0]["accuracy"], abs=0.002)


@pytest.mark.slow
def test_table2_first_trials_match_their_record():
    from feeler.experiments.transition import TransitionConfig, run_transition

    rec = _record("table2/table2.json")
    row = next(r for r in rec["rows"]
               if r["pair"] == ["computer_room", "carpet"] and r["method"] == "windowless")
    got = run_transition(TransitionConfig(pair=("computer_room", "carpet"), train_s=10.0,
                                          method="windowless", n_trials=2, seed=0))
    assert [t["outcome"] for t in got.numbers["trials"]] == row["outcomes"][:2]


def test_distance_matches_its_record():
    from feeler.experiments.distance import DistanceConfig, run

    for model in ("line", "mechanics"):
        rec = _record(f"distance/{model}.json")
        got = run(DistanceConfig(model=model))
        assert got.numbers["combined"] == pytest.approx(rec["combined"], abs=1e-6)


@pytest.mark.slow
def test_borealtc_first_split_matches_its_record():
    from feeler.evaluation import evaluate
    from feeler.models import make_model
    from feeler.signals import load_dataset, make_windows

    data = ROOT / ".." / "shared" / "data" / "borealtc"
    if not data.is_dir():
        pytest.skip("BorealTC is not beside this checkout")
    rec = _record("borealtc/imu_paper8_runs.json")
    ds = load_dataset(data, channels=rec["channels"])
    w = make_windows(ds, window_s=rec["window_s"])
    res = evaluate(w, make_model("mlp", channels=w.channels), protocol="runs", n_splits=1,
                   seed=rec["seed"])
    # The MLP's training follows floating-point rounding (the CPU's BLAS kernels, its threads):
    # this split has given 60.7 % (the record, an Intel Xeon), 62.7 % and 65.1 % (an AMD EPYC,
    # alone and within the whole suite). The check is that the recorded protocol reproduces
    # within the spread between splits (std 5 points); the paper's protocol gives 82 to 84 %.
    assert res.accuracies[0] == pytest.approx(rec["accuracies"][0], abs=0.06)


@pytest.mark.slow
def test_contour_classifier_matches_its_record():
    from feeler.experiments.contour import ContourExperimentConfig, build_setup

    rec = _record("contour/contour1000.json")
    setup = build_setup(ContourExperimentConfig(seed=rec["seed"]))
    assert setup.info["train_runs"] == rec["setup"]["train_runs"]
    # an MLP as well: 0.99 in the record, 0.98 within the whole suite on another CPU
    assert setup.info["held_out_accuracy_track_terrains"] == pytest.approx(
        rec["setup"]["held_out_accuracy_track_terrains"], abs=0.025)


@pytest.mark.slow
def test_localization_first_run_matches_its_record():
    from feeler.experiments.localization import LocalizationConfig, run

    rec = _record("localization/fast_tracked_particle.json")
    got = run(LocalizationConfig(filter="particle", start="tracked", runs=1,
                                 seconds=rec["seconds"], seed=rec["provenance"]["seed"],
                                 observations="fast"))
    assert got.numbers["final_error_m"][0] == pytest.approx(rec["final_error_m"][0], abs=0.01)
    assert got.numbers["odometry_final_error_m"][0] == pytest.approx(
        rec["odometry_final_error_m"][0], abs=1e-6)
