"""The rod paper's reproduction end to end, on a tiny configuration."""

from __future__ import annotations

import json

import pytest

from feeler.errors import ParameterError
from feeler.reproduce import giguere2009
from feeler.reproduce.giguere2009 import Giguere2009Config


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    cfg = Giguere2009Config(
        windows_s=(1.0, 2.0),
        n_splits=2,
        pca_splits=1,
        seconds_per_class=8.0,
        runs_per_class=2,
        contour_loops=1,
        contour_seconds_per_class=40.0,
        contour_runs_per_class=4,
        contour_surfaces=("grass", "paving"),
        table2_trials=1,
        clustering_quick=True,
    )
    calls = []

    def progress(desc, total):
        calls.append((desc, total))
        return lambda n=1: None

    res = giguere2009.run(out, config=cfg, progress=progress)
    return out, res, calls


def test_writes_report_figures_and_results(tiny_report):
    out, res, _ = tiny_report
    for name in (
        "trajectory.png",
        "report.md",
        "report.html",
        "results.json",
        "confusion.png",
        "pca.png",
        "signals.png",
        "phase.png",
    ):
        assert (out / name).stat().st_size > 0, name
    assert json.loads((out / "results.json").read_text())["table1"].keys() == res["table1"].keys()


def test_table1_has_both_protocols_and_the_outdoor_row(tiny_report):
    _, res, _ = tiny_report
    assert set(res["table1"]) == {"1s/paper", "1s/runs", "2s/paper", "2s/runs"}
    for d in res["table1"].values():
        assert d["classes"] == sorted(giguere2009.PAPER["per_class_1s"])
        assert d["accuracy_mean"] > 0.3  # ten surfaces: chance is 0.1
        assert "outdoor" in d["subsets"]
        assert d["n_runs"] == 20


def test_report_names_protocols_and_paper_figures(tiny_report):
    out, _, _ = tiny_report
    md = (out / "report.md").read_text()
    assert "random split of windows" in md and "by run" in md
    assert "| 1 s | all surfaces | 90.0 |" in md
    assert "| 1 s | outdoor only (trained on all) | 98.85 |" in md
    assert "Fig. 3" in md and "kurtosis" in md


def test_phase_randomisation_keeps_spectrum_changes_histogram(tiny_report):
    _, res, _ = tiny_report
    pr = res["phase_randomization"]
    assert pr["max_amplitude_difference"] < 1e-9
    k0, k1 = pr["stats"]["kurtosis"]
    assert abs(k0 - k1) > 1.0  # the impulsive paving signal loses its heavy tails


def test_pca_sweep_covers_every_dimension(tiny_report):
    _, res, calls = tiny_report
    for sweep in res["pca"].values():
        assert sweep["n_components"] == list(range(1, 9))
        assert len(sweep["test_mean"]) == 8
    assert ("PCA sweep (runs)", 8) in calls


def test_contour_section_reports_a_completed_loop(tiny_report):
    out, res, _ = tiny_report
    c = res["contour"]["result"]
    assert c["loops"] == 1 and not c["lost"]
    assert 0.5 < c["left_on_track"] <= 1.0 and 0.5 < c["right_on_track"] <= 1.0
    assert (out / "trajectory.png").stat().st_size > 0
    md = (out / "report.md").read_text()
    assert "contour following" in md
    assert "| inner sensor on the track (%) — feeler's left, the paper's right (assumed) | 94.2 |" in md
    assert "Where feeler falls short, and why" in md and "feeler.synth.physical" in md


def test_table2_has_three_pairs_for_both_models(tiny_report):
    out, res, _ = tiny_report
    rows = res["table2"]
    assert {tuple(r["pair"]) for r in rows} == {
        ("terrazzo", "tiled_linoleum"),
        ("untiled_linoleum", "tiled_linoleum"),
        ("computer_room", "carpet"),
    }
    assert {r["method"] for r in rows} == {"windowless", "windowless-linear", "gmm"}
    for r in rows:
        assert r["successes"] + r["failures"] == r["n_trials"] == 1
    assert "Table II" in (out / "report.md").read_text()


def test_clustering_table_covers_every_method(tiny_report):
    out, res, _ = tiny_report
    methods = {r["method"] for r in res["clustering"]}
    assert methods == {
        "gmm", "hmm", "kmeans", "window", "windowless", "windowless-hmm", "windowless-knn",
        "windowless-linear",
    }
    best = {}
    for r in res["clustering"]:
        best[r["data"]] = max(best.get(r["data"], 0.0), r["accuracy"])
    # the best method finds the two synthetic states (best permutation of 2 labels: >= 0.5)
    assert best["synthetic-switching"] > 0.8 and best["synthetic-textured"] > 0.8
    assert "windowless method and competitors" in (out / "report.md").read_text()


def test_bad_config_is_refused():
    with pytest.raises(ParameterError, match="n_splits must be >= 1"):
        Giguere2009Config(n_splits=0)
    with pytest.raises(ParameterError, match="windows_s must be positive"):
        Giguere2009Config(windows_s=(-1.0,))


def test_every_row_with_a_paper_figure_is_compared(tiny_report):
    from feeler.reproduce.targets_rod import giguere2009_targets

    from .test_shortfalls import assert_every_figure_row_is_a_target

    out, res, _ = tiny_report
    md = (out / "report.md").read_text()
    targets = giguere2009_targets(res, giguere2009.PAPER, windows_s=(1.0, 2.0))
    n = assert_every_figure_row_is_a_target(md, targets)
    assert n >= 2 + 10 + 3 + 4  # Table I (1 s), ten surfaces, Table II, contour
    section = md.split("## Where feeler falls short, and why")[1].split("\n## ")[0]
    assert f"All {len(targets)} rows" in section
    for t in targets:
        assert (f"| {t.what} |" in section) is t.missed, t.what
