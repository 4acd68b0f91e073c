"""One small cell of each published experiment, rerun and held to its committed record.

The records in ``docs/results/`` come from long runs (``make results``); here a seed, trial,
split or mean of each is rerun and must give the record's number. Each check says what it
guards and why its tolerance is what it is. Deterministic parts (windows, splits, seeded
data, trial outcomes) are held exactly. Where a cell trains scikit-learn's MLP, its number
follows the rounding of the BLAS kernels (the CPU's instruction set, the thread count); the
tolerance is then a few times the spread measured by ``python benchmarks/cell_spread.py``
(recorded in ``benchmarks/results/cell_spread.{md,json}``: each cell rerun in fresh
processes under 1 and 2 OpenBLAS threads and under older CPUs' kernels), and smaller than the
effect the check guards. A single split of BorealTC's MLP moved by 4.6 points from its
record, as much as the effects it would guard, so no check holds one split of an MLP.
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
    """Guards the windowless clustering on synthetic-textured data, seed 0 (88.45 %).

    No MLP: a seeded float64 EM whose only freedom is rounding in sums; tolerance 0.2 points
    (not a measured spread — cell_spread has no clustering cell), four of its 2000 samples;
    the gaps it guards are 13 points to EM-GMM and 7 to windowless-hmm in this column.
    """
    from feeler.experiments.clustering import ClusterConfig, run_cell

    rec = _record("clustering/synthetic-textured_windowless.json")
    got = run_cell(ClusterConfig(data="synthetic-textured", method="windowless", seed=0))
    assert got.numbers["accuracy"] == pytest.approx(rec["per_seed"][0]["accuracy"], abs=0.002)


@pytest.mark.slow
def test_table2_first_trials_match_their_record():
    """Guards Table II's first two trials of windowless, computer room / carpet: their
    outcomes (detected, early false, missed) exactly."""
    from feeler.experiments.transition import TransitionConfig, run_transition

    rec = _record("table2/table2.json")
    row = next(r for r in rec["rows"]
               if r["pair"] == ["computer_room", "carpet"] and r["method"] == "windowless")
    got = run_transition(TransitionConfig(pair=("computer_room", "carpet"), train_s=10.0,
                                          method="windowless", n_trials=2, seed=0))
    assert [t["outcome"] for t in got.numbers["trials"]] == row["outcomes"][:2]


def test_distance_matches_its_record():
    """Guards the whisker distance errors (6.77 and 5.05 mm): least squares on seeded data,
    held to 1e-6 mm, rounding only."""
    from feeler.experiments.distance import DistanceConfig, run

    for model in ("line", "mechanics"):
        rec = _record(f"distance/{model}.json")
        got = run(DistanceConfig(model=model))
        assert got.numbers["combined"] == pytest.approx(rec["combined"], abs=1e-6)


def _borealtc_windows(rec: dict):
    from feeler.signals import load_dataset, make_windows

    data = ROOT / ".." / "shared" / "data" / "borealtc"
    if not data.is_dir():
        pytest.skip("BorealTC is not beside this checkout")
    return make_windows(load_dataset(data, channels=rec["channels"]), window_s=rec["window_s"])


@pytest.mark.slow
def test_borealtc_windows_and_splits_match_their_record():
    """Guards the deterministic half of the BorealTC table: reading the recordings, cutting
    the 1.7 s windows and the by-run protocol's 25 splits. Exact: nothing here rounds."""
    import numpy as np

    from feeler.evaluation import make_splitter

    rec = _record("borealtc/imu_paper8_runs.json")
    w = _borealtc_windows(rec)
    assert (len(w), w.n_runs, list(w.classes)) == (rec["n_windows"], rec["n_runs"],
                                                   rec["classes"])
    splitter = make_splitter("runs", n_splits=rec["n_splits"], random_state=rec["seed"])
    classes = np.asarray(w.classes)
    held_out = sum((w.y[test][:, None] == classes[None, :]).sum(axis=0)
                   for _, test in splitter.split(w.X, w.y, w.groups))
    # the record's confusion counts sum, per true class, the windows held out over the splits
    assert held_out.tolist() == [sum(row) for row in rec["confusion_counts"]]


@pytest.mark.slow
def test_borealtc_mean_of_25_splits_matches_its_record():
    """Guards the README's BorealTC accuracy (IMU, paper-8 features, by run): the MLP's mean
    over the 25 splits.

    Tolerance 1 point: across the kernels the mean moved by 0.17 points between settings and
    by at most 0.35 from the record (64.33 %: 64.68 % with AVX2 kernels, 64.57 % with AVX,
    64.50 % with SSE4.2 ones; ``benchmarks/results/cell_spread.md``) while the first split
    moved by 1.3 between settings and 4.6 from the record; the smallest effect
    the README's BorealTC table shows is 6.1 points (IMU against IMU + wheel service with
    these features), the others 14 (paper-8 against rich features) and 19 (by run against
    the paper's random split).
    """
    import joblib

    from feeler.evaluation import evaluate
    from feeler.models import make_model

    rec = _record("borealtc/imu_paper8_runs.json")
    w = _borealtc_windows(rec)
    with joblib.parallel_config(n_jobs=2):
        res = evaluate(w, make_model("mlp", channels=w.channels), protocol="runs",
                       n_splits=rec["n_splits"], seed=rec["seed"])
    assert res.accuracies.mean() == pytest.approx(rec["accuracy_mean"], abs=0.01)


@pytest.mark.slow
def test_table1_first_seed_matches_its_record():
    """Guards Table I (synthetic rod, paper protocol, the paper's MLP on paper-8 features):
    seed 0's data exactly (windows and runs per window length), and its mean accuracy over
    the 5 splits at 1 s and at 4 s.

    Tolerance 1 point: across the kernels these means moved by at most 0.25 (1 s) and 0.17
    points (4 s) between settings and by 0.46 and 0.67 points from the record (the gain by
    0.42 and 1.1)
    (``benchmarks/results/cell_spread.md``); the effect Table I shows is the gain of the 4 s
    window over the 1 s one: 5.1 points for this seed, 3.6 on average over the five seeds
    (the paper: 4.6). That gain must hold as well.
    """
    import joblib

    from feeler.experiments.table1 import Table1SeedsConfig, run_table1_seeds

    rec = _record("table1/table1.json")
    cfg = rec["config"]
    with joblib.parallel_config(n_jobs=2):
        got = run_table1_seeds(Table1SeedsConfig(
            seeds=(0,), seconds_per_class=cfg["seconds_per_class"],
            runs_per_class=cfg["runs_per_class"], n_splits=cfg["n_splits"],
            protocols=("paper",)))
    cells = got.numbers["per_seed"][0]["cells"]
    want = rec["per_seed"][0]["cells"]
    for key in ("1s/paper", "4s/paper"):
        assert (cells[key]["n_windows"], cells[key]["n_runs"]) == (
            want[key]["n_windows"], want[key]["n_runs"]), key
        assert cells[key]["accuracy_mean"] == pytest.approx(want[key]["accuracy_mean"],
                                                            abs=0.01), key
    assert cells["4s/paper"]["accuracy_mean"] > cells["1s/paper"]["accuracy_mean"]


@pytest.mark.slow
def test_contour_classifier_matches_its_record():
    """Guards the contour experiment's classifier: its split of the seeded runs exactly, and
    its accuracy on the held-out runs of the track's two terrains (grass and paving, 100
    one-second windows; 99 % in the record) — what the follower steers by.

    Tolerance 2 points, two windows in a hundred: across the kernels it gave 98 % or 99 %,
    one window apart (``benchmarks/results/cell_spread.md``); a classifier that failed on the
    track's terrains would lose tens of points (ten classes: chance is 10 %).
    """
    from feeler.experiments.contour import ContourExperimentConfig, build_setup

    rec = _record("contour/contour1000.json")
    setup = build_setup(ContourExperimentConfig(seed=rec["seed"]))
    assert setup.info["train_runs"] == rec["setup"]["train_runs"]
    assert setup.info["test_runs"] == rec["setup"]["test_runs"]
    assert setup.info["train_windows"] == rec["setup"]["train_windows"]
    assert setup.info["held_out_accuracy_track_terrains"] == pytest.approx(
        rec["setup"]["held_out_accuracy_track_terrains"], abs=0.02)


@pytest.mark.slow
def test_localization_first_run_matches_its_record():
    """Guards the tracked particle filter's first run: dead reckoning exactly (1e-6 m) and
    the filter's final error within 1 cm (not a measured spread: a seeded filter whose
    resampling could flip on rounding), against 4.4 cm in the record and 16.6 cm for dead
    reckoning on the same run."""
    from feeler.experiments.localization import LocalizationConfig, run

    rec = _record("localization/fast_tracked_particle.json")
    got = run(LocalizationConfig(filter="particle", start="tracked", runs=1,
                                 seconds=rec["seconds"], seed=rec["provenance"]["seed"],
                                 observations="fast"))
    assert got.numbers["final_error_m"][0] == pytest.approx(rec["final_error_m"][0], abs=0.01)
    assert got.numbers["odometry_final_error_m"][0] == pytest.approx(
        rec["odometry_final_error_m"][0], abs=1e-6)
